// Plots with gnuplot (pngcairo). A missing gnuplot is not an error: the helpers return
// false and the caller warns in run.log and summary.json.
#pragma once

#include <string>
#include <vector>

namespace colearn::host::run {

class RunFolder;

/// One curve: a CSV column, its legend title, and whether it is drawn dashed.
struct PlotSeries {
  std::string column;
  std::string title;  // "" = the column name
  bool dashed = false;
};

struct PlotRequest {
  std::string csv;       // file name inside the run folder, e.g. "metrics.csv"
  std::string x_column;  // e.g. "epoch" (the row number is used if empty)
  std::vector<PlotSeries> series;
  std::string title;
  std::string x_label, y_label;
  std::string png;  // file name inside the run folder, e.g. "plots/accuracy.png"
  bool log_y = false;
};

/// True if a usable gnuplot with the pngcairo terminal is on PATH (checked once).
bool gnuplot_available();

/// Draws `request` with gnuplot into the run folder (written atomically). Returns "" on
/// success, else the reason (gnuplot missing, a column absent, gnuplot's error output).
std::string plot_csv_columns(const RunFolder& folder, const PlotRequest& request);

}  // namespace colearn::host::run
