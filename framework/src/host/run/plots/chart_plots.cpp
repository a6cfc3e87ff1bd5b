// Bars and stacked traces with gnuplot (chart_plots.hpp). One script body is emitted twice,
// once per terminal: gnuplot's replot does not repeat a multiplot.
#include "host/run/plots/chart_plots.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "host/base/csv_table.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/plots/plots.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

namespace {

std::string beside(const std::string& png, const char* extension) {
  fs::path path(png);
  path.replace_extension(extension);
  return path.string();
}

std::string reference_lines(const std::vector<double>& ys) {
  std::string out = "unset arrow\nunset label\n";  // the body runs twice, once per terminal
  for (double y : ys)
    out += fmt::format(
        "set arrow from graph 0, first {0} to graph 1, first {0} nohead dashtype 2 linewidth 1.5 linecolor rgb 'black' front\n"
        "set label {1} at graph 1, first {0} offset 0.5,0 textcolor rgb 'black'\n",
        y, gnuplot_quoted(fmt::format("{:g}", y)));
  return out;
}

/// The bar chart's data as gnuplot reads it: no quotes (gnuplot splits on every ','), so a
/// category's commas become ';'.
std::string bar_data(const BarChart& chart) {
  base::CsvWriter out;
  out.text("category");
  for (const BarSeries& s : chart.series) out.text(s.title).text(s.title + " error");
  out.end_row();
  for (std::size_t c = 0; c < chart.categories.size(); ++c) {
    std::string category = chart.categories[c];
    std::replace(category.begin(), category.end(), ',', ';');
    std::replace(category.begin(), category.end(), '"', '\'');
    out.text(category);
    for (const BarSeries& s : chart.series) {
      const double v = c < s.values.size() ? s.values[c] : NAN;
      const double e = c < s.errors.size() && std::isfinite(s.errors[c]) ? s.errors[c] : 0.0;
      out.number(v).number(std::isfinite(v) ? e : NAN);
    }
    out.end_row();
  }
  return out.str();
}

std::size_t longest_category(const BarChart& chart) {
  std::size_t longest = 0;
  for (const std::string& c : chart.categories) longest = std::max(longest, c.size());
  return longest;
}

std::string bars_body(const BarChart& chart, const std::string& data_file) {
  std::string body = "set datafile separator ','\nset datafile missing 'nan'\nset format y '%g'\n";
  body += fmt::format("set title {}\nset xlabel {}\nset ylabel {}\n", gnuplot_quoted(chart.title),
                      gnuplot_quoted(chart.x_label), gnuplot_quoted(chart.y_label));
  body += "set style data histograms\nset style histogram errorbars gap 1 linewidth 1\n"
          "set style fill solid 0.7 border -1\nset boxwidth 0.9\nset grid ytics\nset key outside top right\n"
          "set xtics rotate by -45 nomirror\n";
  // A label turned by 45 degrees reaches down 0.7 of its length, a character being about
  // 0.6 of a line high: 0.45 lines per character.
  body += fmt::format("set bmargin {}\n", std::min<std::size_t>(60, 3 + longest_category(chart) * 40 / 100));
  body += chart.log_y ? "set logscale y\n" : "unset logscale y\nset yrange [0:*]\n";
  body += reference_lines(chart.y_lines);
  std::vector<std::string> plots;
  int color = 0;
  for (std::size_t s = 0; s < chart.series.size(); ++s) {
    const bool hatched = chart.series[s].hatched && s > 0;
    if (!hatched) ++color;
    plots.push_back(fmt::format("{} skip 1 using {}:{}{} linecolor {} fillstyle {} title {}",
                                s == 0 ? gnuplot_quoted(data_file) : "''", 2 * s + 2, 2 * s + 3, s == 0 ? ":xtic(1)" : "",
                                color, hatched ? "pattern 4 border" : "solid 0.7 border -1",
                                gnuplot_quoted(chart.series[s].title)));
  }
  std::string joined;
  for (std::size_t i = 0; i < plots.size(); ++i) joined += (i ? ", \\\n     " : "") + plots[i];
  return body + "plot " + joined + "\nunset output\n";
}

/// The column number (from 1) of `name` in the CSV `file`; throws naming both.
std::size_t column_number(const std::string& file, const std::string& name) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw Error(fmt::format("{}: no such table", file));
  const std::vector<std::string> header = csv_header(file);
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw Error(fmt::format("{} has no column '{}'", file, name));
  return static_cast<std::size_t>(it - header.begin()) + 1;
}

std::string traces_body(const TraceFigure& figure) {
  // Fixed margins keep the panels' time axes aligned; the one legend is the first panel's.
  std::string body = "set datafile separator ','\nset datafile missing 'nan'\nset grid\nset format y '%g'\n"
                     "set lmargin at screen 0.08\nset rmargin at screen 0.7\nset key at screen 0.72, screen 0.96 left top Left reverse\n";
  body += reference_lines(figure.y_lines);
  body += fmt::format("set multiplot layout {},1 title {}\n", figure.panels.size(), gnuplot_quoted(figure.title));
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const TracePanel& panel = figure.panels[p];
    body += fmt::format("set title {}\nset ylabel {}\nset xlabel {}\n", gnuplot_quoted(panel.title),
                        gnuplot_quoted(panel.y_label), gnuplot_quoted(p + 1 == figure.panels.size() ? figure.x_label : ""));
    body += panel.log_y ? "set logscale y\n" : "unset logscale y\n";
    std::vector<std::string> curves;
    for (std::size_t c = 0; c < panel.curves.size(); ++c) {
      const TraceCurve& curve = panel.curves[c];
      const std::size_t x = column_number(curve.file, figure.x_column);
      const std::size_t y = column_number(curve.file, curve.column);
      const std::string value = curve.scale == 1.0 ? fmt::format("{}", y) : fmt::format("(${}*{})", y, curve.scale);
      curves.push_back(fmt::format("{} skip 1 using {}:{} with lines linewidth 1.2 linecolor {} {}",
                                   gnuplot_quoted(curve.file), x, value, c + 1,
                                   curve.title.empty() ? "notitle" : "title " + gnuplot_quoted(curve.title)));
    }
    std::string joined;
    for (std::size_t i = 0; i < curves.size(); ++i) joined += (i ? ", \\\n     " : "") + curves[i];
    body += "plot " + joined + "\n";
    if (p == 0) body += "unset key\n";
  }
  return body + "unset multiplot\nset key\nunset output\n";
}

/// Each curve's table relative to `folder` (the figure's), so a moved study still reads.
std::string traces_sources(const TraceFigure& figure, const fs::path& folder) {
  base::CsvWriter out;
  out.row({"panel", "curve", "file", "x", "column", "scale"});
  for (const TracePanel& panel : figure.panels)
    for (const TraceCurve& curve : panel.curves)
      out.text(panel.title).text(curve.title).text(fs::path(curve.file).lexically_relative(folder).string())
          .text(figure.x_column).text(curve.column).number(curve.scale).end_row();
  return out.str();
}

}  // namespace

std::string plot_bars(const BarChart& chart, const std::string& png) {
  if (chart.categories.empty() || chart.series.empty()) return fmt::format("{}: nothing to draw", png);
  const std::string data_file = beside(png, ".csv");
  std::error_code ec;
  fs::create_directories(fs::path(png).parent_path(), ec);
  write_file_atomic(data_file, bar_data(chart));
  const std::size_t longest = longest_category(chart);
  const int width = static_cast<int>(std::clamp<std::size_t>(
      200 + chart.categories.size() * (24 + 14 * chart.series.size()), 960, 4800));
  const int height = static_cast<int>(std::clamp<std::size_t>(480 + longest * 6, 600, 1600));
  return render_gnuplot(png, [&](const std::string& png_temp, const std::string& svg_temp) {
    const std::string body = bars_body(chart, data_file);
    return gnuplot_output("pngcairo", width, height, png_temp) + body + gnuplot_output("svg", width, height, svg_temp) + body;
  });
}

std::string plot_traces(const TraceFigure& figure, const std::string& png) {
  if (figure.panels.empty()) return fmt::format("{}: nothing to draw", png);
  std::error_code ec;
  fs::create_directories(fs::path(png).parent_path(), ec);
  write_file_atomic(beside(png, ".csv"), traces_sources(figure, fs::path(png).parent_path()));
  const int height = static_cast<int>(std::min<std::size_t>(80 + 300 * figure.panels.size(), 3000));
  return render_gnuplot(png, [&](const std::string& png_temp, const std::string& svg_temp) {
    const std::string body = traces_body(figure);
    return gnuplot_output("pngcairo", 1200, height, png_temp) + body + gnuplot_output("svg", 1200, height, svg_temp) + body;
  });
}

}  // namespace colearn::host::run
