// `colearn report`: the model (build_report) in the format asked for, or the --reference table.
#include "host/report/report.hpp"

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "host/report/report_parts.hpp"

namespace colearn::host::report {

std::string make_report(const ReportOptions& options) {
  if (options.reference.empty() && !options.figures_folder.empty())
    throw Error("report: --figures draws a reference file's figures; it goes with --reference");
  if (options.reference.empty()) {
    const Report report = build_report(options);
    if (options.format == "csv") return render_csv(report);
    if (options.format == "json") return render_json(report);
    if (options.format == "html") return render_html(report, ".");
    return render_markdown(report);
  }
  if (!options.group_by.empty()) throw Error("report: --group-by makes its own table; it does not go with --reference");
  if (options.format != "md" && options.format != "csv" && options.format != "json")
    throw Error(fmt::format("report: --format: expected md, csv or json, got '{}'", options.format));
  if (options.paths.empty()) throw Error("report: expected at least one run or sweep folder");
  const Report runs = detail::collect_runs(options, {});
  return detail::reference_report(runs.runs, options.reference, options.format, options.figures_folder);
}

}  // namespace colearn::host::report
