// `colearn report`: a table of the final metrics of run folders (a sweep folder stands for
// its runs), optionally beside reference numbers (e.g. the paper's Table I).
#pragma once

#include <string>
#include <vector>

namespace colearn::host::run {

struct ReportOptions {
  std::vector<std::string> paths;  // run folders or sweep folders
  std::string reference;           // YAML of reference numbers ("" = none), see docs/experiments.md
  std::string format = "md";       // md | csv
};

/// The report text. Throws colearn::Error naming the path for a folder without
/// summary.json (or runs), an unreadable summary, or a bad reference file
/// (config::LocatedError at FILE:LINE:COL).
std::string make_report(const ReportOptions& options);

}  // namespace colearn::host::run
