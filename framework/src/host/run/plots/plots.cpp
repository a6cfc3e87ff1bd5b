// gnuplot plots of CSV columns. The script goes to gnuplot's stdin through the host's one
// subprocess runner (posix_spawnp, not system(), which would ignore SIGINT while it waits).
#include "host/run/plots/plots.hpp"

#include <algorithm>
#include <filesystem>
#include <mutex>

#include <unistd.h>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "host/base/csv_table.hpp"
#include "host/base/subprocess.hpp"
#include "host/run/files/run_folder.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

namespace {

/// Runs gnuplot on `script` (its stdin); `output` gets what it printed. Returns its exit
/// status, or -1 if it could not be started.
int run_gnuplot(const std::string& script, std::string& output) {
  base::SubprocessOptions options;
  options.input = script;
  const base::SubprocessResult r = base::run_subprocess({"gnuplot"}, options);
  output = r.out + r.err;
  return r.started ? r.exit_code : -1;
}

}  // namespace

bool gnuplot_available() {
  static std::once_flag once;
  static bool available = false;
  std::call_once(once, [] {
    std::string output;
    available = run_gnuplot("set terminal pngcairo\n", output) == 0;
  });
  return available;
}

std::vector<std::string> csv_header(const std::string& path) {
  // A tracking table can be large; only its first row is read.
  base::CsvReader reader(path, {std::uint64_t{1} << 40, std::size_t{1} << 20}, "table to plot");
  std::vector<std::string> header;
  if (!reader.next(header)) header.clear();
  return header;
}

std::string gnuplot_quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') out += "\\n";
    else out += c;
  }
  return out + "\"";
}

std::string gnuplot_output(const std::string& terminal, int width, int height, const std::string& file) {
  return fmt::format("set terminal {} size {},{} noenhanced\nset output {}\n", terminal, width, height, gnuplot_quoted(file));
}

std::string render_gnuplot(const std::string& png,
                           const std::function<std::string(const std::string&, const std::string&)>& make_script) {
  if (!gnuplot_available()) return "gnuplot (with the pngcairo terminal) was not found on PATH";
  fs::path svg_path(png);
  svg_path.replace_extension(".svg");
  const std::string svg = svg_path.string();
  const std::string temp_png = fmt::format("{}.tmp-{}.png", png, ::getpid());
  const std::string temp_svg = fmt::format("{}.tmp-{}.svg", svg, ::getpid());
  std::string script;
  try {
    script = make_script(temp_png, temp_svg);
  } catch (const Error& error) {
    return error.what();
  }
  std::error_code ec;
  fs::create_directories(fs::path(png).parent_path(), ec);
  std::string output;
  const int status = run_gnuplot(script, output);
  if (status != 0 || !fs::exists(temp_png) || !fs::exists(temp_svg)) {
    fs::remove(temp_png, ec);
    fs::remove(temp_svg, ec);
    return fmt::format("gnuplot failed on {} (exit {}): {}", fs::path(png).filename().string(), status, output);
  }
  for (const auto& [from, to] : {std::pair{temp_png, png}, std::pair{temp_svg, svg}}) {
    fs::rename(from, to, ec);
    if (ec) return fmt::format("cannot rename {} to {}: {}", from, to, ec.message());
  }
  return "";
}

std::string plot_script(const RunFolder& folder, const PlotRequest& request,
                        const std::vector<std::pair<std::string, std::vector<std::string>>>& headers,
                        const std::string& png_file, const std::string& svg_file) {
  // gnuplot counts columns from 1.
  const auto index_of = [&](const std::string& csv, const std::string& name) {
    for (const auto& [file, header] : headers) {
      if (file != csv) continue;
      for (std::size_t i = 0; i < header.size(); ++i)
        if (header[i] == name) return std::to_string(i + 1);
    }
    throw Error(fmt::format("{} has no column '{}'", csv, name));
  };
  std::string script = "set terminal pngcairo size 960,600 noenhanced\n";
  script += fmt::format("set output {}\nset datafile separator ','\nset datafile missing 'nan'\n", gnuplot_quoted(png_file));
  script += fmt::format("set title {}\nset xlabel {}\nset ylabel {}\nset grid\nset key outside right\n",
                        gnuplot_quoted(request.title), gnuplot_quoted(request.x_label), gnuplot_quoted(request.y_label));
  if (request.log_y) script += "set logscale y\n";
  if (!request.y_lines.empty() && !request.log_y) {
    // The autoscaled axis reaches every reference line (margins near 1 still show their 0).
    const auto [low, high] = std::minmax_element(request.y_lines.begin(), request.y_lines.end());
    script += fmt::format("set yrange [*<{}:{}<*]\n", *low, *high);
  }
  for (double y : request.y_lines)
    script += fmt::format("set arrow from graph 0, first {0} to graph 1, first {0} nohead dashtype 4 linecolor rgb 'black'\n", y);
  for (const auto& [x, label] : request.x_marks) {
    script += fmt::format("set arrow from first {0}, graph 0 to first {0}, graph 1 nohead dashtype 3 linecolor rgb 'gray40'\n", x);
    script += fmt::format("set label {} at first {}, graph 0.97 offset 0.5,0 textcolor rgb 'gray40'\n", gnuplot_quoted(label), x);
  }
  std::vector<std::string> curves;
  int color = 0;
  for (const PlotSeries& s : request.series) {
    const std::string& csv = s.csv.empty() ? request.csv : s.csv;
    const std::string x = request.x_column.empty() ? "0" : index_of(csv, request.x_column);  // 0: the row number
    const std::string y = s.scale == 1.0 ? index_of(csv, s.column) : fmt::format("(${}*{})", index_of(csv, s.column), s.scale);
    if (!s.dashed || curves.empty()) ++color;
    curves.push_back(fmt::format("{} skip 1 using {}:{} with {} linecolor {} dashtype {} title {}", gnuplot_quoted(folder.file(csv)), x,
                                 y, request.markers ? "linespoints" : "lines", color, s.dashed ? 2 : 1,
                                 gnuplot_quoted(s.title.empty() ? s.column : s.title)));
  }
  if (curves.empty()) throw Error("nothing to plot");
  script += "plot ";
  for (std::size_t i = 0; i < curves.size(); ++i) script += (i ? ", \\\n     " : "") + curves[i];
  // The same figure as SVG: vector, for a paper.
  script += fmt::format("\nset terminal svg size 960,600 noenhanced\nset output {}\nreplot\nunset output\n", gnuplot_quoted(svg_file));
  return script;
}

std::string plot_csv_columns(const RunFolder& folder, const PlotRequest& request) {
  return render_gnuplot(folder.file(request.png), [&](const std::string& png, const std::string& svg) {
    std::vector<std::pair<std::string, std::vector<std::string>>> headers;
    for (const PlotSeries& s : request.series) {
      const std::string& csv = s.csv.empty() ? request.csv : s.csv;
      if (std::none_of(headers.begin(), headers.end(), [&](const auto& h) { return h.first == csv; }))
        headers.emplace_back(csv, csv_header(folder.file(csv)));
    }
    return plot_script(folder, request, headers, png, svg);
  });
}

}  // namespace colearn::host::run
