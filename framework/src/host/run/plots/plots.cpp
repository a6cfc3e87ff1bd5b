// gnuplot plots of CSV columns. The script is written to a temp file in the run folder
// and run with posix_spawn (not system(), which would ignore SIGINT while it waits).
#include "host/run/plots/plots.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "host/run/files/run_folder.hpp"

extern char** environ;

namespace colearn::host::run {

namespace fs = std::filesystem;

namespace {

/// Runs `gnuplot <args...>` with stdin from /dev/null and stdout+stderr into `log_file`.
/// Returns the exit status, or -1 if it could not be started.
int run_gnuplot(const std::vector<std::string>& args, const std::string& log_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> argv_text{"gnuplot"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> csv_header(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> columns;
  std::stringstream fields(line);
  for (std::string field; std::getline(fields, field, ',');) columns.push_back(field);
  return columns;
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

bool gnuplot_available() {
  static std::once_flag once;
  static bool available = false;
  std::call_once(once, [] {
    char pattern[] = "/tmp/colearn-gnuplot-XXXXXX";
    const int fd = ::mkstemp(pattern);
    if (fd < 0) return;
    ::close(fd);
    available = run_gnuplot({"-e", "set terminal pngcairo"}, pattern) == 0;
    ::unlink(pattern);
  });
  return available;
}

std::string plot_csv_columns(const RunFolder& folder, const PlotRequest& request) {
  if (!gnuplot_available()) return "gnuplot (with the pngcairo terminal) was not found on PATH";
  const std::string csv = folder.file(request.csv);
  const std::vector<std::string> header = csv_header(csv);
  auto index_of = [&](const std::string& name) -> int {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i) + 1;  // gnuplot counts from 1
    return 0;
  };
  std::string x_using = "0";  // row number
  if (!request.x_column.empty()) {
    const int x = index_of(request.x_column);
    if (x == 0) return fmt::format("{} has no column '{}'", request.csv, request.x_column);
    x_using = std::to_string(x);
  }
  const std::string png = folder.file(request.png);
  std::error_code ec;
  fs::create_directories(fs::path(png).parent_path(), ec);
  const std::string temp_png = fmt::format("{}.tmp-{}.png", png, ::getpid());
  std::string script = "set terminal pngcairo size 960,600 noenhanced\n";
  script += fmt::format("set output {}\nset datafile separator ','\nset datafile missing 'nan'\n", quoted(temp_png));
  script += fmt::format("set title {}\nset xlabel {}\nset ylabel {}\nset grid\nset key outside right\n",
                        quoted(request.title), quoted(request.x_label), quoted(request.y_label));
  if (request.log_y) script += "set logscale y\n";
  std::vector<std::string> curves;
  int color = 0;
  for (const PlotSeries& s : request.series) {
    const int y = index_of(s.column);
    if (y == 0) return fmt::format("{} has no column '{}'", request.csv, s.column);
    // A dashed series shares the colour of the solid one before it (train vs test).
    if (!s.dashed || curves.empty()) ++color;
    curves.push_back(fmt::format("{} skip 1 using {}:{} with linespoints linecolor {} dashtype {} title {}",
                                 quoted(csv), x_using, y, color, s.dashed ? 2 : 1,
                                 quoted(s.title.empty() ? s.column : s.title)));
  }
  if (curves.empty()) return "nothing to plot";
  script += "plot ";
  for (std::size_t i = 0; i < curves.size(); ++i) script += (i ? ", \\\n     " : "") + curves[i];
  script += "\n";

  const std::string script_file = fmt::format("{}.tmp-{}.gp", png, ::getpid());
  const std::string log_file = fmt::format("{}.tmp-{}.log", png, ::getpid());
  {
    std::ofstream out(script_file);
    out << script;
    if (!out) return fmt::format("cannot write the gnuplot script {}", script_file);
  }
  const int status = run_gnuplot({script_file}, log_file);
  const std::string output = read_text(log_file);
  fs::remove(script_file, ec);
  fs::remove(log_file, ec);
  if (status != 0 || !fs::exists(temp_png)) {
    fs::remove(temp_png, ec);
    return fmt::format("gnuplot failed on {} (exit {}): {}", request.png, status, output);
  }
  fs::rename(temp_png, png, ec);
  if (ec) return fmt::format("cannot rename {} to {}: {}", temp_png, png, ec.message());
  return "";
}

}  // namespace colearn::host::run
