// The `figures:` section: the figures a study declares across its runs (docs/figures.md),
// read strictly like every host section (host_sections.cpp: figure_schema, panel_schema).
// Figures are drawn from results, never change them: the section is left out of every
// sweep point's config and of the sweep's config hash, as `launcher:` is.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "host/config/node.hpp"

namespace colearn::host::config {

struct Sweep;

/// One panel of a trace figure: a column of a table every chosen run wrote.
struct FigurePanel {
  std::string table;   // a CSV file of the run folder, e.g. tracking_online.csv
  std::string column;  // by name, e.g. error_norm
  std::string title, y_label;
  double scale = 1.0;  // values times this (m -> mm: 1000)
  bool log_y = false;
};

/// A figure of the study: `cells` draws final measures per sweep cell (mean and sample std
/// over the seeds, as bars), `trace` draws time series of chosen runs (one panel per table
/// column, one curve per run). `select` picks cells or runs by their axis values. A trace
/// without `select` is a figure of each run: every point of a sweep draws it in its own
/// folder (when output.plots); every other figure is the sweep's, drawn once it ends.
struct FigureSpec {
  std::string name;  // figures/<name>.png, .svg and .csv in the run or sweep folder
  std::string kind;  // cells | trace
  std::string title, x_label, y_label;
  bool log_y = false;
  std::vector<double> lines;          // horizontal reference lines (a target)
  std::vector<std::string> measures;  // cells: final measures of summary.json
  double scale = 1.0;                 // cells: the measures times this
  std::string x = "t";                // trace: the x column of every panel's table
  std::vector<FigurePanel> panels;    // trace
  /// Grid key (or `seed`) -> the value texts or `sweep.labels` names a cell or run may have.
  std::vector<std::pair<std::string, std::vector<std::string>>> select;
  SourceLocation where;

  bool per_run() const { return kind == "trace" && select.empty(); }
};

/// Reads `figures:` (absent or null: none), every figure checked against the sweep it draws
/// from: unique names, the keys each kind needs, `select` naming grid axes (or seed) and
/// values they have, and a trace choosing at most kMaxTraceCurves runs. LocatedErrors.
std::vector<FigureSpec> read_figures(const Node* node, const Sweep& sweep);

/// The texts `select` may name value `index` (`value`) of grid axis `key` by: the value as
/// written (a map or list in flow YAML) and its `sweep.labels` name, if any. The one rule
/// for reading a selection and for matching it against a sweep's points.
std::vector<std::string> axis_value_names(const Sweep& sweep, const std::string& key, std::size_t index,
                                          const Node& value);

/// Curves one trace figure may draw: more is a legend nobody reads.
inline constexpr std::size_t kMaxTraceCurves = 12;

}  // namespace colearn::host::config
