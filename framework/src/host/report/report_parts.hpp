// The pieces of `colearn report` behind report.hpp: discovery, the run files, the config
// columns. Used by the report's own .cpp files only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "host/report/report.hpp"

namespace colearn::host::report::detail {

/// A run found by discovery: a run folder, or a sweep's point that has none yet.
struct RunLocation {
  std::string path;        // the folder (for a pending point: where it would be)
  std::string name;        // ReportRun::name
  std::string short_name;  // ReportRun::short_name
  std::string sweep;       // ReportRun::sweep
  bool pending = false;    // a sweep's point without a folder
  bool has_summary = false, has_config = false;
  /// The run's epoch table: metrics.csv, or a control run's offline_metrics.csv (its
  /// metrics are named "offline_" + column in summary.json); "" if it has none.
  std::string metrics_file, metrics_prefix;
};

struct Discovery {
  std::vector<RunLocation> runs;
  std::vector<std::string> notes;
};

/// Every run under `paths`, each folder listed once: a run folder (summary.json or
/// config.yaml) is a leaf; a sweep folder (manifest.json, sweep.log or sweep.csv) gives its
/// points in the manifest's order (those without a folder as pending) and then any other
/// run folder in it, its attempts/ noted; any other folder is walked into. Throws
/// colearn::Error naming a path that is not a folder or holds no run.
Discovery discover_runs(const std::vector<std::string>& paths);

/// What of metrics.csv to gather besides an unfinished run's last logged epoch.
struct LogRequest {
  bool min_max = false;  // per column over the rows (--at min, max; best of an unfinished run)
  bool epoch = false;    // the row of epoch `epoch_value` (--at epoch=N)
  double epoch_value = 0;
  bool best = false;     // min and max of an unfinished run (--at best: its summary has none)
};

/// One entry of a run's config.yaml, flattened: a leaf as its dotted key and its text, and
/// every map also as a whole (its flow YAML), so that a key that is a value in one run and a
/// map in another can be shown as one column.
struct ConfigEntry {
  std::string key, value;
  bool is_map = false;
};

/// The run at `where` as its files say. `config` gets its flattened config.yaml. Throws
/// colearn::Error naming the file (and the field or line) for a damaged file.
ReportRun read_run(const RunLocation& where, const LogRequest& log, std::vector<ConfigEntry>& config);

/// Reads a metrics table (metrics.csv) a row at a time into `out`: the last evaluated row
/// (its values named prefix + column, as summary.json's final names them), and what
/// `request` asks for. Throws colearn::Error "FILE:LINE: ..." for a damaged table.
void read_metrics_log(const std::filesystem::path& file, const std::string& prefix, const LogRequest& request,
                      ReportRun::Logged& out);

/// The config columns of many runs, linear in their entries: keys and values are interned,
/// so a run costs a few bytes per key.
class ConfigColumns {
 public:
  /// Adds the next run's entries (runs in report order).
  void add(const std::vector<ConfigEntry>& entries);
  /// The keys whose values differ between the runs (missing in some counts as differing),
  /// sorted; a key that is a value in some runs and a map in others is one key (its map on
  /// one line), its sub-keys not shown; output, data_dir, plugin_path and description left
  /// out (they name the machine, not the experiment).
  std::vector<std::string> differing() const;
  /// Whether any run has `key` (as a value or a map).
  bool known(const std::string& key) const;
  /// Fills each run's ReportRun::config with `keys`.
  void fill(std::vector<ReportRun>& runs, const std::vector<std::string>& keys) const;

 private:
  struct Entry {
    std::uint32_t key, value;
    bool is_map;
  };
  std::uint32_t intern(std::unordered_map<std::string, std::uint32_t>& ids, std::vector<std::string>& texts,
                       const std::string& text);
  std::unordered_map<std::string, std::uint32_t> key_ids_, value_ids_;
  std::vector<std::string> keys_, values_;
  std::vector<bool> leaf_somewhere_, map_somewhere_;  // per key id
  std::vector<std::vector<Entry>> runs_;              // sorted by key id
};

/// The runs under options.paths, read, with their config columns (Report::runs, keys, the
/// --group-by keys filled in ReportRun::config) and discovery's notes.
Report collect_runs(const ReportOptions& options, const LogRequest& log);

/// The --reference table of `runs` in `format`; with `figures_folder`, the reference file's
/// figures drawn into its figures/ too. Throws config::LocatedError at FILE:LINE:COL for a
/// bad reference file, colearn::Error for a figure that could not be drawn.
std::string reference_report(const std::vector<ReportRun>& runs, const std::string& file, const std::string& format,
                             const std::string& figures_folder = "");

/// The Markdown table's words for a row's --at, a run's certificates, a group's statuses and
/// certificates, and what is said under the table: the HTML page says the same.
std::string at_cell(const ReportRow& row, const ReportRun& run);
std::string certificate_cell(const ReportRun& run);
std::string group_status_cell(const ReportGroup& group);
std::string group_certificate_cell(const ReportGroup& group);
std::string footer_text(const Report& report);

/// Shortened text for a list in an error message: the first `most` items, then how many more.
std::string listed(const std::vector<std::string>& items, std::size_t most = 40);

}  // namespace colearn::host::report::detail
