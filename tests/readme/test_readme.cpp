// The README's study commands as a new user types them, with the default output folder
// (runs/ under the working directory): the repository's experiments/ is copied into a
// scratch folder and each command runs there, then again from another working directory
// with the experiment path given from there. Sizes are reduced through overrides only
// (and a tiny MNIST-format data set through $COLEARN_DATA_DIR), so the files and the
// commands are the README's own. Every run must complete; `report` must read the sweep.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "test_plugins.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kColearn = std::string(COLEARN_TEST_BUILD_DIR) + "/bin/colearn";

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFF);
}

/// MNIST's four files with MNIST's names and shapes (28x28 images, labels 0-9), n images each.
void write_tiny_mnist(const colearn::test::TempDir& tmp, const std::string& dir, std::uint32_t n) {
  for (const char* split : {"train", "t10k"}) {
    std::string images, labels;
    put_u32(images, 0x00000803);
    put_u32(images, n);
    put_u32(images, 28);
    put_u32(images, 28);
    put_u32(labels, 0x00000801);
    put_u32(labels, n);
    std::uint32_t state = split[0] == 't' && split[1] == 'r' ? 7u : 11u;
    for (std::uint32_t i = 0; i < n; ++i) {
      const int label = static_cast<int>(i % 10);
      labels += static_cast<char>(label);
      for (int p = 0; p < 28 * 28; ++p) {
        state = state * 1103515245u + 12345u;
        const bool lit = p / 78 == label;  // a band of rows per class
        images += static_cast<char>(lit ? 200 : (state >> 16) % 40);
      }
    }
    tmp.write(dir + "/" + split + "-images-idx3-ubyte", images);
    tmp.write(dir + "/" + split + "-labels-idx1-ubyte", labels);
  }
}

struct Command {
  int exit_code = -1;
  std::string out, err;
  std::string last_line() const {
    std::istringstream lines(out);
    std::string line, last;
    while (std::getline(lines, line))
      if (!line.empty()) last = line;
    return last;
  }
};

/// `cd <cwd> && build/bin/colearn <args>`, as typed (the binary by its absolute path).
Command in_folder(const colearn::test::TempDir& tmp, const fs::path& cwd, const std::string& args) {
  static int counter = 0;
  const std::string tag = tmp.file("cmd" + std::to_string(++counter));
  const std::string line = "cd '" + cwd.string() + "' && COLEARN_DATA_DIR='" + tmp.file("data") + "' " + kColearn +
                           " " + args + " >" + tag + ".out 2>" + tag + ".err";
  const int status = std::system(line.c_str());
  Command c;
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  c.out = read_file(tag + ".out");
  c.err = read_file(tag + ".err");
  return c;
}

nlohmann::json summary_of(const fs::path& folder) {
  return nlohmann::json::parse(read_file((folder / "summary.json").string()));
}

// The README's commands (checked to be in README.md, so the two cannot drift apart) and
// the overrides that make them small.
const std::string kDefaultRun = "run experiments/default.yaml";
const std::string kSgdRun = "run experiments/mnist_sgd.yaml learner.params.learning_rate=0.05 seed=2";
const std::string kValidate = "validate experiments/table1/collab_depth6.yaml";
const std::string kOfflineVsOnline = "run experiments/robot/offline_vs_online.yaml";
const std::string kChattering = "run experiments/robot/chattering.yaml -j 2";
const std::string kSmallSupervised = " 'schedule.phases=[{phase: pretrain, epochs: 1}, {phase: finetune, epochs: 1}]'";
const std::string kSmallControl =
    " control.collect.duration=1.5 control.track.duration=1.0"
    " 'schedule.phases=[{phase: pretrain, epochs: 1}, {phase: finetune, epochs: 1}]'";

/// The experiment path as typed from `cwd`: "experiments/..." from the copy's top, or
/// "../repo/experiments/..." from a sibling folder.
std::string from(const std::string& prefix, const std::string& command) {
  const std::size_t space = command.find(' ');
  return command.substr(0, space + 1) + prefix + command.substr(space + 1);
}

/// The one run folder that appeared under <cwd>/runs since `before` (names listed).
fs::path new_folder(const fs::path& runs, std::vector<std::string>& seen) {
  fs::path found;
  for (const auto& entry : fs::directory_iterator(runs)) {
    const std::string name = entry.path().filename().string();
    if (std::find(seen.begin(), seen.end(), name) != seen.end()) continue;
    seen.push_back(name);
    found = entry.path();
  }
  return found;
}

void run_the_readme(const colearn::test::TempDir& tmp, const fs::path& cwd, const std::string& prefix) {
  INFO("working directory " << cwd << ", experiment paths prefixed '" << prefix << "'");
  const fs::path runs = cwd / "runs";
  std::vector<std::string> seen;

  const Command default_run = in_folder(tmp, cwd, from(prefix, kDefaultRun) + kSmallSupervised + " --quiet");
  INFO(default_run.err);
  REQUIRE(default_run.exit_code == 0);
  fs::path folder = new_folder(runs, seen);
  CHECK(fs::equivalent(folder, default_run.last_line()));
  CHECK(summary_of(folder)["status"] == "completed");

  const Command sgd = in_folder(tmp, cwd, from(prefix, kSgdRun) + " 'schedule.phases=[{phase: train, epochs: 1}]' --quiet");
  INFO(sgd.err);
  REQUIRE(sgd.exit_code == 0);
  CHECK(summary_of(new_folder(runs, seen))["status"] == "completed");

  const Command validate = in_folder(tmp, cwd, from(prefix, kValidate));
  INFO(validate.err);
  CHECK(validate.exit_code == 0);

  const Command robot = in_folder(tmp, cwd, from(prefix, kOfflineVsOnline) + kSmallControl + " --quiet");
  INFO(robot.err);
  REQUIRE(robot.exit_code == 0);
  folder = new_folder(runs, seen);
  const nlohmann::json robot_summary = summary_of(folder);
  CHECK(robot_summary["status"] == "completed");
  CHECK(robot_summary["final"].contains("online_rms_error"));
  CHECK(fs::exists(folder / "robot_log.csv"));

  // The full grid (3 activations x 4 plant conditions x 2 learning signals), one seed.
  const Command chattering =
      in_folder(tmp, cwd, from(prefix, kChattering) + kSmallControl + " 'sweep.seeds=[1]' --quiet");
  INFO(chattering.err);
  REQUIRE(chattering.exit_code == 0);
  CHECK(chattering.err.empty());  // --quiet, and every point completed
  folder = new_folder(runs, seen);
  std::size_t points = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_directory()) continue;
    ++points;
    INFO(entry.path());
    CHECK(summary_of(entry.path())["status"] == "completed");
  }
  CHECK(points == 24);

  const Command report = in_folder(tmp, cwd, "report runs/" + folder.filename().string());
  INFO(report.err);
  REQUIRE(report.exit_code == 0);
  CHECK(std::count(report.out.begin(), report.out.end(), '\n') >= 24);
}

}  // namespace

TEST_CASE("README: the study commands with the default output folder, from the top and from elsewhere",
          "[readme][e2e]") {
  const std::string readme = read_file(std::string(COLEARN_TEST_SOURCE_DIR) + "/README.md");
  for (const std::string& command : {kDefaultRun, kSgdRun, kValidate, kOfflineVsOnline, kChattering})
    CHECK_THAT(readme, Catch::Contains("build/bin/colearn " + command));

  colearn::test::TempDir tmp;
  write_tiny_mnist(tmp, "data/mnist", 60);
  const fs::path repo = tmp.path() / "repo";
  fs::create_directories(repo);
  fs::copy(fs::path(COLEARN_TEST_SOURCE_DIR) / "experiments", repo / "experiments", fs::copy_options::recursive);
  const fs::path elsewhere = tmp.path() / "elsewhere";
  fs::create_directories(elsewhere);

  SECTION("from the top of the repository") { run_the_readme(tmp, repo, ""); }
  SECTION("from another working directory") { run_the_readme(tmp, elsewhere, "../repo/"); }
}
