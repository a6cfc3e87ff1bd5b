// `colearn report`: what a set of run folders holds, as one table. Three steps, apart so
// that another renderer (HTML) needs only the model:
//   discovery  the runs under the given folders (report_discovery.cpp): run folders, sweep
//              folders (their points named "<sweep>/<point>"), folders of them, nested;
//   the model  each run as its own files say (report_run_files.cpp: summary.json,
//              config.yaml, metrics.csv, read as carefully as user input), and the table
//              made of them (report_model.cpp): the columns, each run's values at --at,
//              sorting, groups;
//   renderers  md, csv and json (report_render.cpp), the HTML page (report_html.cpp,
//              its script report_html_script.cpp); --reference (report_reference.cpp).
// It reads config.yaml as written: no plugin library is loaded.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace colearn::host::report {

struct ReportOptions {
  std::vector<std::string> paths;  // run folders, sweep folders, folders holding them
  std::string reference;           // YAML of reference numbers ("" = none), see docs/experiments.md
  /// With --reference: the folder its figures (the reference file's `figures:`) are drawn
  /// into, as figures/NAME.png, .svg and .csv; "" = none drawn.
  std::string figures_folder;
  std::string format = "md";       // md | csv | json | html (links relative to the working directory)
  /// Metric columns: empty = the runs' headline metrics (summary.json "headline"); "all" =
  /// every metric; otherwise names, where '*' matches any text ("test_acc_*").
  std::vector<std::string> metrics;
  /// Which value of a metric: last (the final one; a run that did not finish: its last
  /// logged epoch), best ("best": max accuracy, min MSE), min / max over the rows of
  /// metrics.csv, or epoch=N (that row of metrics.csv).
  std::string at = "last";
  /// Column to sort the rows by (a metric, a config key, run, status, ...); "-NAME" descending.
  std::string sort;
  /// Config keys to group the runs by: one row per group, mean, sample std and n of each
  /// metric over the completed runs of the group (the other keys: seeds).
  std::vector<std::string> group_by;
};

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

/// One convergence certificate of a run (summary.json "convergence"): a margin that must be
/// > 0 at every step checked.
struct Certificate {
  std::string name;
  double min = kNoValue;  // smallest value over the run (NaN: not finite, null in the file)
  std::uint64_t violating_steps = 0, steps_checked = 0;
  bool held() const { return steps_checked > 0 && violating_steps == 0; }
};

/// A run's certificates in one word: held (all, at every step), violated (one at some
/// step), unchecked (one was checked at no step), none (the run has none: its learner
/// certifies nothing), not recorded (no final summary: running, killed, pending).
enum class CertificateState { Held, Violated, Unchecked, None, NotRecorded };
const char* to_string(CertificateState state);

/// Where a run's metric values come from.
enum class ValueSource { Final, LastLogged, Best, Min, Max, Epoch, Nothing };

/// One run as its folder says (or a sweep's point that has no folder yet: status pending).
struct ReportRun {
  std::string name;        // unique in the report: its path below the folder given; "<sweep>/<point>"
  std::string short_name;  // the Markdown table's: a sweep's point by its number, "<sweep>/003"
  std::string path;        // its folder as found
  std::string sweep;       // the sweep folder's name below the folder given, "" for a lone run
  std::string experiment;
  std::string status;      // summary.json's; killed: process gone or no summary.json; pending
  std::string message;
  std::map<std::string, double> finals;  // summary.json "final" (non-finite values left out)
  std::map<std::string, double> best;    // summary.json "best"
  std::vector<std::string> headline;     // summary.json "headline"
  std::vector<Certificate> certificates;
  CertificateState certificate_state = CertificateState::NotRecorded;
  std::size_t warning_count = 0;
  std::vector<std::string> warnings;  // their text (the first ones, limits::kMaxSummaryWarnings)

  /// metrics.csv (offline_metrics.csv of a control run), when read: for a run that did not
  /// finish, and for --at min, max, epoch=N.
  struct Logged {
    bool read = false;
    std::size_t rows = 0;
    double first_epoch = kNoValue, last_epoch = kNoValue;  // of any row
    double last_evaluated_epoch = kNoValue;                // of the row `last` comes from
    std::map<std::string, double> last;                    // the last evaluated row, as finals
    std::map<std::string, double> min, max, at_epoch;      // over the rows; the row of --at epoch=N
  } logged;

  /// The config keys the report shows (those that differ between the runs, and the
  /// --group-by keys): dotted key -> value on one line (a map as flow YAML). A key the
  /// run's config.yaml does not have is absent.
  std::map<std::string, std::string> config;
};

/// One row of the table: a run with its metric values at --at.
struct ReportRow {
  std::size_t run = 0;          // index into Report::runs
  ValueSource source = ValueSource::Nothing;
  double epoch = kNoValue;      // the epoch the values are of, when it is one epoch
  std::vector<double> values;   // per Report::metrics, NaN = none
};

/// A metric over the completed runs of a group.
struct GroupStat {
  double mean = kNoValue, std = kNoValue;  // std: sample standard deviation (n - 1)
  std::size_t n = 0;
};

/// One row of a --group-by table.
struct ReportGroup {
  std::vector<std::string> values;  // per Report::group_by; "" where the key is missing
  std::size_t runs = 0;
  std::map<std::string, std::size_t> statuses;  // status -> runs
  std::size_t certificates_violated = 0;        // runs whose certificate was violated
  std::size_t certificates_held = 0;            // runs whose certificates all held
  std::size_t warnings = 0;                     // summed over the runs
  std::vector<GroupStat> stats;                 // per Report::metrics
};

/// The report's model: what every renderer shows.
struct Report {
  std::vector<ReportRun> runs;         // in discovery order
  std::vector<std::string> keys;       // config columns: keys whose values differ between the runs
  std::vector<std::string> metrics;    // metric columns, headline order
  std::vector<std::string> certificates;  // every certificate name of the runs, in first-seen order
  std::string at = "last";
  std::vector<ReportRow> rows;         // sorted as asked
  std::vector<std::string> group_by;   // empty: no groups
  std::vector<ReportGroup> groups;     // sorted as asked
  std::vector<std::string> notes;      // said under the table (folders set aside, ...)
};

/// The model for `options` (without --reference). Throws colearn::Error for a bad option
/// and for a metric, --at, --sort or --group-by that matches nothing, naming what exists.
Report build_report(const ReportOptions& options);

std::string render_markdown(const Report& report);
std::string render_csv(const Report& report);
std::string render_json(const Report& report);

/// The report as one self-contained HTML page (styles and script inlined, nothing fetched):
/// the runs table sortable and filterable, a --group-by table above it, a violated
/// certificate flagged, links to each run's folder, config.yaml and run.log, and the
/// figures (PNG, SVG) each run folder and its plots/ hold. Links are relative to `base`, the
/// folder the page is written into. Every text is escaped.
std::string render_html(const Report& report, const std::string& base);

/// Writes `<folder>/report.html` atomically: build_report(options) over `folder` (the only
/// path of options.paths), rendered with links relative to `folder`. Returns the file's path.
std::string write_html_report(ReportOptions options, const std::string& folder);

/// The report text in options.format, or the --reference table. Throws as build_report
/// does, and config::LocatedError at FILE:LINE:COL for a bad reference file.
std::string make_report(const ReportOptions& options);

}  // namespace colearn::host::report
