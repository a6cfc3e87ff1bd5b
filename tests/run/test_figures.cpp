// The per-run figures (issue 22 item 1): which columns of which table each figure draws, in
// which unit, as lines; drawn by gnuplot as PNG and SVG when it is installed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <regex>

#include "colearn/error.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/plots/metric_plots.hpp"
#include "host/run/plots/plots.hpp"
#include "host/tasks/control/tracking_figures.hpp"
#include "cli_process.hpp"
#include "test_plugins.hpp"
#include <fmt/format.h>

namespace fs = std::filesystem;
using Catch::Contains;
using colearn::host::run::PlotRequest;
using colearn::host::run::RunFolder;

namespace {

const char* kTrackingHeader = "t,x0,x1,x2,x_d0,x_d1,x_d2,error0,error1,error2,error_norm,q_dot_cmd0,q_dot_cmd1,"
                              "gain_sub1,gain_bound_sub1,margin_sub1,loop_margin_sub1\n";

/// A tracking table of `rows` periods: error_norm 0.002 m at every one.
std::string tracking_table(int rows) {
  std::string text = kTrackingHeader;
  for (int i = 0; i < rows; ++i)
    text += fmt::format("{},0,0,0,0,0,0,0,0,0,0.002,{},{},0.01,0.02,0.5,{}\n", i * 0.01, 0.1 * i, -0.1 * i, 0.3 - 0.01 * i);
  return text;
}

std::string script_of(const RunFolder& folder, const PlotRequest& request) {
  std::vector<std::pair<std::string, std::vector<std::string>>> headers;
  for (const char* csv : {"tracking_frozen.csv", "tracking_online.csv"}) {
    std::vector<std::string> columns;
    std::string text = kTrackingHeader;
    text.pop_back();
    for (std::size_t start = 0;;) {
      const std::size_t comma = text.find(',', start);
      columns.push_back(text.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    headers.emplace_back(csv, columns);
  }
  return colearn::host::run::plot_script(folder, request, headers, "out.png", "out.svg");
}

}  // namespace

TEST_CASE("control figures: frozen and online error in one figure in mm, q_dot_cmd per joint, gain and margins",
          "[figures]") {
  colearn::test::TempDir tmp;
  tmp.write("tracking_frozen.csv", tracking_table(5));
  tmp.write("tracking_online.csv", tracking_table(5));
  const RunFolder folder(tmp.path().string());
  const std::vector<PlotRequest> figures = colearn::host::control::tracking_figures(folder, 2);
  REQUIRE(figures.size() == 4);
  CHECK(figures[0].png == "plots/tracking_error.png");
  CHECK(figures[0].y_label == "tracking error (mm)");
  const std::string error = script_of(folder, figures[0]);
  // error_norm is column 11 of both tables, times 1000 (m -> mm), lines without markers.
  CHECK_THAT(error, Contains(folder.file("tracking_frozen.csv") + "\" skip 1 using 1:($11*1000) with lines"));
  CHECK_THAT(error, Contains(folder.file("tracking_online.csv") + "\" skip 1 using 1:($11*1000) with lines"));
  CHECK_THAT(error, !Contains("linespoints"));
  CHECK_THAT(error, Contains("set terminal svg") && Contains("set output \"out.svg\"") && Contains("replot"));
  CHECK_THAT(error, Contains("set xlabel \"t (s)\"") && Contains("set ylabel \"tracking error (mm)\""));

  const std::string command = script_of(folder, figures[1]);
  CHECK_THAT(command, Contains("using 1:12 with lines linecolor 1 dashtype 1 title \"joint 0 online\""));
  CHECK_THAT(command, Contains("using 1:12 with lines linecolor 1 dashtype 2 title \"joint 0 frozen\""));
  CHECK_THAT(command, Contains("using 1:13 with lines linecolor 2 dashtype 1 title \"joint 1 online\""));

  CHECK(figures[2].png == "plots/online_gain.png");
  const std::string gain = script_of(folder, figures[2]);
  CHECK_THAT(gain, Contains("using 1:14 with lines") && Contains("using 1:15 with lines") && Contains("set logscale y"));
  CHECK(figures[3].png == "plots/loop_margin.png");
  const std::string margin = script_of(folder, figures[3]);
  CHECK_THAT(margin, Contains("using 1:16 with lines") && Contains("using 1:17 with lines"));
  CHECK_THAT(margin, Contains("set arrow from graph 0, first 0 to graph 1, first 0 nohead"));
  CHECK_THAT(margin, Contains("set yrange [*<0:0<*]"));  // the 0 line is always on the axis
}

TEST_CASE("control figures: a frozen-only run has no online figures, a column missing is an error naming it", "[figures]") {
  colearn::test::TempDir tmp;
  tmp.write("tracking_frozen.csv", tracking_table(3));
  const RunFolder folder(tmp.path().string());
  const std::vector<PlotRequest> figures = colearn::host::control::tracking_figures(folder, 2);
  REQUIRE(figures.size() == 2);
  CHECK(figures[0].series.size() == 1);
  CHECK(figures[1].series.size() == 2);
  PlotRequest bad = figures[0];
  bad.series[0].column = "error_mm";
  CHECK_THROWS_WITH(script_of(folder, bad), Contains("tracking_frozen.csv has no column 'error_mm'"));
}

TEST_CASE("gnuplot draws a figure as PNG and SVG, the SVG's line through every row", "[figures]") {
  if (!colearn::host::run::gnuplot_available()) {
    WARN("gnuplot is not installed: the figure is not drawn");
    return;
  }
  colearn::test::TempDir tmp;
  tmp.write("tracking_frozen.csv", tracking_table(7));
  tmp.write("tracking_online.csv", tracking_table(7));
  const RunFolder folder(tmp.path().string());
  const std::vector<PlotRequest> figures = colearn::host::control::tracking_figures(folder, 2);
  PlotRequest one = figures[0];
  one.series.erase(one.series.begin() + 1, one.series.end());  // frozen alone: one curve
  REQUIRE(colearn::host::run::plot_csv_columns(folder, one) == "");
  CHECK(fs::file_size(folder.file("plots/tracking_error.png")) > 1000);
  const std::string svg = colearn::test::slurp(folder.file("plots/tracking_error.svg"));
  // gnuplot's svg terminal writes a curve as a coloured path: its key sample "M x,y L x,y",
  // then the curve "M x,y L x,y L x,y ...": 7 rows, 7 points in its last subpath.
  const std::regex curve(R"(<path stroke='rgb\([^']*'  d='([^']*)')");
  std::vector<std::size_t> points;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), curve); it != std::sregex_iterator(); ++it) {
    const std::string d = (*it)[1];
    const std::string last = d.substr(d.rfind('M'));
    points.push_back(static_cast<std::size_t>(std::count(last.begin(), last.end(), ',')));
  }
  CHECK(points == std::vector<std::size_t>{7});
  INFO(svg.substr(0, 3000));
  for (const auto& entry : fs::directory_iterator(folder.file("plots")))
    CHECK(entry.path().filename().string().find(".tmp-") == std::string::npos);
}
