// `colearn report`: a table of the final metrics of run folders (a sweep folder stands for
// its runs), optionally beside reference numbers (e.g. the paper's Table I).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace colearn::host::run {

struct ReportOptions {
  std::vector<std::string> paths;  // run folders or sweep folders
  std::string reference;           // YAML of reference numbers ("" = none), see docs/experiments.md
  std::string format = "md";       // md | csv | json
  /// Metric columns: empty = each run's headline metrics (summary.json "headline"); "all" =
  /// every final metric; otherwise names, where '*' matches any text ("test_acc_*").
  std::vector<std::string> metrics;
  /// Which value of a metric: last (summary.json "final"), best ("best": max accuracy, min
  /// MSE), min / max over the rows of metrics.csv, or epoch=N (that row of metrics.csv).
  std::string at = "last";
  /// Column to sort the rows by (a metric, a config key, run or status); "-NAME" descending.
  std::string sort;
};

/// One run of a report: a folder with summary.json, or one whose run never wrote it.
struct ReportRun {
  std::string path;    // the folder as found
  std::string folder;  // its last component
  /// A sweep point's number ("003" of "003-learner.params.l0=0.01-seed=2"), the folder
  /// name otherwise: the Markdown table's run column (the values are in the key columns).
  std::string short_name;
  std::string experiment;
  std::string status;  // summary.json's status; "killed" when the process is gone (run_state.hpp)
  std::string message;
  std::map<std::string, double> finals, best;
  std::vector<std::string> headline;           // summary.json "headline"
  std::map<std::string, std::string> config;   // config.yaml flattened: dotted key -> one-line value
  std::map<std::string, std::string> config_maps;  // dotted key of each map in it -> the map on one line
};

/// The runs under `paths` (a sweep folder stands for its run folders, in name order).
/// Throws colearn::Error naming a path that is neither.
std::vector<ReportRun> collect_report_runs(const std::vector<std::string>& paths);

/// The config keys whose values differ between `runs` (a key missing in some run counts
/// as differing), in first-seen order; machine-specific keys (output, data_dir,
/// plugin_path) and description are left out. A key that is a value in some runs and a
/// map in others (`hidden_activation: sigmoid` against `{name: leaky_relu, slope: 0.01}`)
/// is one key, its map shown on one line (config_value()).
/// The value of a (differing) key in a run: its leaf value, or its map on one line.
std::string config_value(const ReportRun& run, const std::string& key);
std::vector<std::string> differing_keys(const std::vector<ReportRun>& runs);

/// The report text. Throws colearn::Error naming the path for a folder that is neither a
/// run nor a sweep, an unreadable summary, a bad option, or a bad reference file
/// (config::LocatedError at FILE:LINE:COL).
std::string make_report(const ReportOptions& options);

}  // namespace colearn::host::run
