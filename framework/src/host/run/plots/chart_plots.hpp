// The two figure shapes a study draws across its runs (study_figures.hpp) and a reference
// table draws beside its numbers (report --reference): grouped bars with error bars, and
// time series of several runs in stacked panels. gnuplot draws both, PNG and SVG, and the
// numbers or sources drawn go to a CSV beside them, so a reader can check a figure's rows.
#pragma once

#include <string>
#include <vector>

namespace colearn::host::run {

struct BarSeries {
  std::string title;
  std::vector<double> values;  // one per category; NaN: no bar
  std::vector<double> errors;  // the error bar's half height (a std); empty or NaN: none
  bool hatched = false;        // in the colour of the series before it, hatched (a reference beside ours)
};

/// Bars start at 0 on a linear axis (a bar cut off below a higher start would hide a result).
struct BarChart {
  std::string title, x_label, y_label;
  std::vector<std::string> categories;
  std::vector<BarSeries> series;
  bool log_y = false;
  std::vector<double> y_lines;  // horizontal reference lines
};

struct TraceCurve {
  std::string file;  // a CSV table (absolute path)
  std::string column;
  double scale = 1.0;
  std::string title;  // its legend; "" (one run alone): none
};

struct TracePanel {
  std::string title, y_label;
  bool log_y = false;
  std::vector<TraceCurve> curves;
};

struct TraceFigure {
  std::string title, x_label;
  std::string x_column;  // the same in every table
  std::vector<TracePanel> panels;
  std::vector<double> y_lines;
};

/// Draws `chart` into `png` (absolute) and the SVG beside it; writes the numbers drawn to
/// the CSV beside it (category, then each series' value and error). Returns "" or the problem.
std::string plot_bars(const BarChart& chart, const std::string& png);

/// Draws `figure` into `png` and the SVG beside it, one panel under the other, a curve's
/// colour the same in every panel; writes what each curve was drawn from to the CSV beside
/// it (panel, curve, file, column, scale). Returns "" or the problem (a missing table or column).
std::string plot_traces(const TraceFigure& figure, const std::string& png);

}  // namespace colearn::host::run
