// The README's study commands as a new user types them, with the default output folder
// (runs/ under the working directory): the repository's experiments/ is copied into a
// scratch folder and each command runs there, then again from another working directory
// with the experiment path given from there. Sizes are reduced through overrides only
// (and a tiny MNIST-format data set through $COLEARN_DATA_DIR), so the files and the
// commands are the README's own. Every run must complete; `report` must read the sweep.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "synthetic_idx.hpp"
#include "test_plugins.hpp"

namespace fs = std::filesystem;

namespace {

/// gnuplot draws the figures; without it they are warned about, their data still written.
bool gnuplot_on_path() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

using colearn::test::CliRun;

/// `build/bin/colearn <args>` typed in `cwd` (the binary by its absolute path), with the
/// tiny MNIST-format data as the data cache. Arguments are split on spaces, except inside
/// single quotes, as a shell would.
CliRun in_folder(const colearn::test::TempDir& tmp, const fs::path& cwd, const std::string& command) {
  std::vector<std::string> args;
  std::string word;
  bool quoted = false, any = false;
  for (char c : command) {
    if (c == '\'') {
      quoted = !quoted;
      any = true;
    } else if (c == ' ' && !quoted) {
      if (any) args.push_back(word);
      word.clear();
      any = false;
    } else {
      word += c;
      any = true;
    }
  }
  if (any) args.push_back(word);
  return colearn::test::run_colearn(args, {cwd, {{"COLEARN_DATA_DIR", tmp.file("data")}}});
}

nlohmann::json summary_of(const fs::path& folder) {
  return nlohmann::json::parse(colearn::test::slurp(folder / "summary.json"));
}

// The README's commands (checked to be in README.md, so the two cannot drift apart) and
// the overrides that make them small.
const std::string kDefaultRun = "run experiments/default.yaml";
const std::string kSgdRun = "run experiments/mnist_sgd.yaml learner.params.learning_rate=0.05 seed=2";
const std::string kValidate = "validate experiments/table1/collab_depth6.yaml";
const std::string kOfflineVsOnline = "run experiments/robot/offline_vs_online.yaml";
const std::string kChattering = "run experiments/robot/chattering.yaml -j 2";
const std::string kMujocoOfflineVsOnline = "run experiments/robot/mujoco_offline_vs_online.yaml";
const std::string kMujocoChattering = "run experiments/robot/mujoco_chattering.yaml -j 2";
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

/// The newest folder under `runs`: the one not yet in `seen` (which it is added to).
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

  const CliRun default_run = in_folder(tmp, cwd, from(prefix, kDefaultRun) + kSmallSupervised + " --quiet");
  INFO(default_run.err);
  REQUIRE(default_run.exit_code == 0);
  fs::path folder = new_folder(runs, seen);
  CHECK(fs::equivalent(folder, default_run.last_line()));
  CHECK(summary_of(folder)["status"] == "completed");

  const CliRun sgd = in_folder(tmp, cwd, from(prefix, kSgdRun) + " 'schedule.phases=[{phase: train, epochs: 1}]' --quiet");
  INFO(sgd.err);
  REQUIRE(sgd.exit_code == 0);
  CHECK(summary_of(new_folder(runs, seen))["status"] == "completed");

  const CliRun validate = in_folder(tmp, cwd, from(prefix, kValidate));
  INFO(validate.err);
  CHECK(validate.exit_code == 0);

  const CliRun robot = in_folder(tmp, cwd, from(prefix, kOfflineVsOnline) + kSmallControl + " --quiet");
  INFO(robot.err);
  REQUIRE(robot.exit_code == 0);
  folder = new_folder(runs, seen);
  const nlohmann::json robot_summary = summary_of(folder);
  CHECK(robot_summary["status"] == "completed");
  CHECK(robot_summary["final"].contains("online_rms_error"));
  CHECK(fs::exists(folder / "robot_log.csv"));
  // Its declared figure (the paper's two tracking-error panels) and the numbers' sources.
  CHECK(fs::exists(folder / "figures" / "tracking_error_panels.csv"));
  if (gnuplot_on_path()) CHECK(fs::file_size(folder / "figures" / "tracking_error_panels.png") > 1000);

  // The dynamic arm: its default model is found from any working directory (colearn:ur5e.xml).
  const CliRun dynamic = in_folder(tmp, cwd, from(prefix, kMujocoOfflineVsOnline) + kSmallControl + " --quiet");
  INFO(dynamic.err);
  REQUIRE(dynamic.exit_code == 0);
  folder = new_folder(runs, seen);
  CHECK(summary_of(folder)["status"] == "completed");
  CHECK(summary_of(folder)["control"]["plant"]["loop_delay_steps"] == 0);

  // The full grid (3 activations x 4 plant conditions x 2 learning signals x 2 gain rules), one seed.
  const CliRun chattering =
      in_folder(tmp, cwd, from(prefix, kChattering) + kSmallControl + " 'sweep.seeds=[1]' --quiet");
  INFO(chattering.err);
  REQUIRE(chattering.exit_code == 0);
  CHECK(chattering.err.empty());  // --quiet, and every point completed
  folder = new_folder(runs, seen);
  std::size_t points = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_directory() || entry.path().filename() == "figures") continue;
    ++points;
    INFO(entry.path());
    CHECK(summary_of(entry.path())["status"] == "completed");
  }
  CHECK(points == 48);
  // The study's figures, from its one command (issue 22): the paper's figure, the share of
  // power above 5 Hz and the tracking RMS per cell; the page shows them.
  for (const char* figure : {"paper_figure", "chatter_share", "tracking_rms"}) {
    INFO(figure);
    CHECK(fs::exists(folder / "figures" / (std::string(figure) + ".csv")));
    if (gnuplot_on_path()) CHECK(fs::file_size(folder / "figures" / (std::string(figure) + ".svg")) > 1000);
  }
  if (gnuplot_on_path()) CHECK_THAT(colearn::test::slurp(folder / "report.html"), Catch::Contains("figures/paper_figure.png"));

  const CliRun report = in_folder(tmp, cwd, "report runs/" + folder.filename().string());
  INFO(report.err);
  REQUIRE(report.exit_code == 0);
  CHECK(std::count(report.out.begin(), report.out.end(), '\n') >= 48);
}

}  // namespace

TEST_CASE("README: the study commands with the default output folder, from the top and from elsewhere",
          "[readme][e2e]") {
  const std::string readme = colearn::test::slurp(fs::path(COLEARN_TEST_SOURCE_DIR) / "README.md");
  for (const std::string& command :
       {kDefaultRun, kSgdRun, kValidate, kOfflineVsOnline, kChattering, kMujocoOfflineVsOnline, kMujocoChattering})
    CHECK_THAT(readme, Catch::Contains("build/bin/colearn " + command));

  colearn::test::TempDir tmp;
  colearn::test::write_synthetic_mnist(tmp.path() / "data" / "mnist", 60, 30);
  const fs::path repo = tmp.path() / "repo";
  fs::create_directories(repo);
  fs::copy(fs::path(COLEARN_TEST_SOURCE_DIR) / "experiments", repo / "experiments", fs::copy_options::recursive);
  const fs::path elsewhere = tmp.path() / "elsewhere";
  fs::create_directories(elsewhere);

  SECTION("from the top of the repository") { run_the_readme(tmp, repo, ""); }
  SECTION("from another working directory") { run_the_readme(tmp, elsewhere, "../repo/"); }
}
