// Plots with gnuplot: each figure as PNG (pngcairo) and SVG beside it (the same script
// replotted). gnuplot stays the renderer: one small Debian package, no Python stack in a
// run, and its SVG is vector (third_party_notes/gnuplot.md). A missing gnuplot is not an error: the helpers return
// false and the caller warns in run.log and summary.json.
#pragma once

#include <functional>
#include <string>
#include <vector>
#include <utility>

namespace colearn::host::run {

class RunFolder;

/// One curve: a CSV column by name, its legend title, and whether it is drawn dashed (in
/// the colour of the solid curve before it: train vs test, frozen vs online).
struct PlotSeries {
  PlotSeries(std::string column_name, std::string legend = "", bool dashed_line = false, std::string table = "",
             double factor = 1.0)
      : column(std::move(column_name)), title(std::move(legend)), dashed(dashed_line), csv(std::move(table)), scale(factor) {}
  std::string column;
  std::string title;  // "" = the column name
  bool dashed = false;
  std::string csv;     // the table it is read from; "" = the request's
  double scale = 1.0;  // its values times this (m -> mm: 1000)
};

struct PlotRequest {
  std::string csv;       // file name inside the run folder, e.g. "metrics.csv"
  std::string x_column;  // e.g. "epoch" (the row number is used if empty)
  std::vector<PlotSeries> series;
  std::string title;
  std::string x_label, y_label;
  std::string png;  // file name inside the run folder, e.g. "plots/accuracy.png"; the SVG beside it
  bool log_y = false;
  bool markers = false;         // a point at every row too (epoch curves); time series are lines only
  std::vector<double> y_lines;  // horizontal reference lines (a margin's 0)
  /// Vertical lines at these x, each labelled (the epoch a phase starts at).
  std::vector<std::pair<double, std::string>> x_marks;
};

/// True if a usable gnuplot with the pngcairo terminal is on PATH (checked once).
bool gnuplot_available();

/// The gnuplot script that draws `request` into `png_file` and `svg_file`, the columns
/// found by name in `headers` (file name -> its header). Throws colearn::Error naming the
/// file and the column that is not there.
std::string plot_script(const RunFolder& folder, const PlotRequest& request,
                        const std::vector<std::pair<std::string, std::vector<std::string>>>& headers,
                        const std::string& png_file, const std::string& svg_file);

/// Runs gnuplot on the script `make_script(png_temp, svg_temp)` returns (it writes both
/// files), then renames them onto `png_path` and the SVG beside it: a reader never sees
/// half a figure. Returns "" on success, else the reason (gnuplot missing, a colearn::Error
/// the script maker threw, gnuplot's error output).
std::string render_gnuplot(const std::string& png_path,
                           const std::function<std::string(const std::string&, const std::string&)>& make_script);

/// The gnuplot lines that make the terminal `terminal` ("pngcairo", "svg") write `file`.
std::string gnuplot_output(const std::string& terminal, int width, int height, const std::string& file);

/// `text` as a gnuplot string literal.
std::string gnuplot_quoted(const std::string& text);

/// The header row of a CSV table (only its first row is read); empty if it has none.
std::vector<std::string> csv_header(const std::string& path);

/// Draws `request` with gnuplot into the run folder, PNG and SVG (each written atomically).
/// Returns "" on success, else the reason (gnuplot missing, a column absent, gnuplot's
/// error output).
std::string plot_csv_columns(const RunFolder& folder, const PlotRequest& request);

}  // namespace colearn::host::run
