// Kill, then resume, a control run (issue 9 items 1-2, the control half): the real colearn
// binary running `task: control` is SIGKILLed during online tracking, or interrupted
// (SIGINT) during data collection, and `colearn resume RUN_FOLDER` continues it from its
// checkpoint; the robot log, the offline metrics (timing columns aside), both tracking
// tables and the summary's finals, bests, certificates and control section equal those of
// an uninterrupted run bit for bit (shortest round-trip text: equal text = equal doubles).
#include <chrono>
#include <csignal>
#include <filesystem>
#include <sstream>
#include <thread>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "run_folders.hpp"
#include "colearn/checkpoint.hpp"
#include "test_plugins.hpp"

namespace fs = std::filesystem;
using colearn::test::CliRun;
using colearn::test::finish_colearn;
using colearn::test::only_subfolder;
using colearn::test::run_colearn;
using colearn::test::slurp;
using colearn::test::start_colearn;
using colearn::test::summary_of;
using colearn::test::wait_until;
using colearn::test::without_timing;

namespace {

/// Where a control run's checkpoint stands: its stage, the loop in progress (collect,
/// frozen, online, or "" at a stage boundary) and that loop's period.
struct Position {
  std::string stage, loop;
  std::int64_t step = -1;
};

bool read_position(const fs::path& folder, Position& at) {
  try {
    const auto c = colearn::CheckpointReader::from_file((folder / "checkpoint.ckpt").string());
    at.stage = c.get_string("control.stage");
    at.loop = c.has("control.collect.step") ? "collect" : c.has("control.track.mode") ? c.get_string("control.track.mode") : "";
    at.step = at.loop == "collect" ? c.get_int("control.collect.step")
              : at.loop.empty()    ? -1
                                   : c.get_int("control.track.step");
    return true;
  } catch (const std::exception&) {
    return false;  // none yet (or a control stage record not written yet)
  }
}

/// A short control case with sensor noise (3 normal draws a period: the noise stream's
/// Box-Muller spare is pending at every other period boundary) and one period of command
/// latency (a queued command in the plant's state), the collaborative learner updated
/// online, checkpoints every 5 ms.
struct Control {
  colearn::test::TempDir tmp;
  std::string experiment;

  Control(double collect_seconds, double track_seconds) {
    experiment = tmp.write("control.yaml", R"(name: control_resumable
task: control
seed: 3
plant:
  plugin: ur5e
  params: {hold: [0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0], noise_q: 0.0002, latency_steps: 1}
learner:
  plugin: collaborative
  params:
    hidden: [12, 24, 24]
    hidden_activation: sigmoid
    output_activation: identity
    collab_activation: identity
    precision: double
    pretrain: {l0: 0.05}
    finetune: {l0: 0.05}
    online: {l0: 0.05}
schedule:
  phases:
    - {phase: pretrain, epochs: 2}
    - {phase: finetune, epochs: 1}
  limit_train: 1500
evaluation: {every_epochs: 1}
output: {plots: false, checkpoint_seconds: 0.005}
control:
  trajectory: {plugin: circle, params: {centre_from_q: [0.0, -1.2, 1.5], radius: 0.1, period: 10.0, plane: xz}}
  collect: {duration: )" + std::to_string(collect_seconds) +
                                               R"(, perturbation: 0.1}
  track: {duration: )" + std::to_string(track_seconds) +
                                               R"(, modes: [frozen, online]}
)");
  }

  CliRun run(const std::string& out) const {
    return run_colearn({"run", experiment, "--out", tmp.file(out), "--quiet"}, {tmp.path(), {}});
  }
  colearn::test::CliProcess start(const fs::path& runs) const {
    return start_colearn({"run", experiment, "--out", runs.string(), "--quiet"}, {tmp.path(), {}});
  }
};

void require_same_results(const fs::path& resumed, const fs::path& whole) {
  for (const char* table : {"robot_log.csv", "tracking_frozen.csv", "tracking_online.csv"}) {
    INFO(table);
    REQUIRE(fs::exists(resumed / table));
    CHECK(slurp(resumed / table) == slurp(whole / table));
  }
  CHECK(without_timing(slurp(resumed / "offline_metrics.csv")) == without_timing(slurp(whole / "offline_metrics.csv")));
  const nlohmann::json a = summary_of(resumed), b = summary_of(whole);
  CHECK(a["status"] == "completed");
  CHECK(a["final"].dump() == b["final"].dump());
  CHECK(a["best"].dump() == b["best"].dump());
  CHECK(a["convergence"].dump() == b["convergence"].dump());
  CHECK(a["control"].dump() == b["control"].dump());
  CHECK(a["headline"].dump() == b["headline"].dump());
  CHECK(a["resumes"].get<int>() >= 1);
  CHECK_FALSE(fs::exists(resumed / "checkpoint.ckpt"));  // a completed run keeps no resume state
}

}  // namespace

TEST_CASE("a control run killed during online tracking resumes to the numbers of an uninterrupted run",
          "[resume][control]") {
  Control c(20.0, 40.0);
  const CliRun whole = c.run("whole");
  INFO(whole.err);
  REQUIRE(whole.exit_code == 0);

  // Kill it once its checkpoint is one from inside the online loop (periodic writes, every
  // 5 ms); if the kill lands after the run ended, that attempt proves nothing: run again.
  const fs::path runs = c.tmp.path() / "runs";
  fs::path folder;
  Position at;
  const auto inside_online = [&] { return read_position(folder, at) && at.loop == "online" && at.step > 0; };
  bool killed_inside = false;
  for (int attempt = 0; attempt < 5 && !killed_inside; ++attempt) {
    std::error_code ignored;
    fs::remove_all(runs, ignored);
    auto process = c.start(runs);
    REQUIRE(wait_until([&] {
      folder = only_subfolder(runs);
      return !folder.empty() && inside_online();
    }));
    ::kill(process.pid, SIGKILL);
    CHECK(finish_colearn(process).exit_code == 128 + SIGKILL);
    killed_inside = inside_online();
  }
  REQUIRE(killed_inside);
  INFO("killed with a checkpoint at online tracking period " << at.step);
  CHECK(at.stage == "tracking");
  CHECK(summary_of(folder)["status"] == "running");  // as the killed process left it
  const CliRun report = run_colearn({"report", folder.string(), "--format", "csv"});
  CHECK_THAT(report.out, Catch::Contains(",killed"));

  const CliRun resumed = run_colearn({"resume", folder.string(), "--quiet"});
  INFO(resumed.err);
  REQUIRE(resumed.exit_code == 0);
  CHECK(resumed.last_line() == fs::absolute(folder).lexically_normal().string());
  CHECK_THAT(slurp(folder / "run.log"), Catch::Contains("resuming a control run at its tracking stage"));
  CHECK_THAT(slurp(folder / "run.log"), Catch::Contains("online tracking continues from the checkpoint"));
  require_same_results(folder, whole.last_line());
}

TEST_CASE("a control run interrupted (SIGINT) during data collection resumes exactly", "[resume][control]") {
  Control c(600.0, 5.0);
  const CliRun whole = c.run("whole");
  INFO(whole.err);
  REQUIRE(whole.exit_code == 0);

  const fs::path runs = c.tmp.path() / "runs";
  const auto process = c.start(runs);
  fs::path folder;
  Position at;
  REQUIRE(wait_until([&] {
    folder = only_subfolder(runs);
    return !folder.empty() && read_position(folder, at) && at.loop == "collect" && at.step > 0;
  }));
  ::kill(process.pid, SIGINT);
  const CliRun stopped = finish_colearn(process);
  CHECK(stopped.exit_code == 130);
  const nlohmann::json summary = summary_of(folder);
  CHECK(summary["status"] == "interrupted");
  CHECK(summary["message"] == "interrupted during data collection");
  REQUIRE(read_position(folder, at));
  INFO("interrupted with a checkpoint at collection period " << at.step);
  CHECK(at.stage == "collect");
  CHECK(at.loop == "collect");
  CHECK(at.step > 0);
  CHECK(at.step < 60000);

  const CliRun resumed = run_colearn({"resume", folder.string(), "--quiet"});
  INFO(resumed.err);
  REQUIRE(resumed.exit_code == 0);
  require_same_results(folder, whole.last_line());
}
