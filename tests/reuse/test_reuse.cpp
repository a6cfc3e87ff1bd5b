// Reusing a model: a small supervised run on MNIST keeps model.ckpt; `colearn eval` on it
// gives the run's final metrics bit for bit (the same evaluation code on the same state;
// JSON numbers are written in shortest round-trip form, so equal doubles parse equal); a
// run with init_from that run and no training epochs gives them too; another learner or
// another hidden size is refused at the init_from key, naming both sides; validate refuses
// a missing folder and a folder without a model, writing nothing.
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "colearn/checkpoint.hpp"
#include "run_folders.hpp"
#include "synthetic_idx.hpp"
#include "test_plugins.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using colearn::test::CliRun;
using colearn::test::run_colearn;
using colearn::test::slurp;

namespace {

/// $COLEARN_DATA_DIR when it holds MNIST (the real files), else a synthetic set in `tmp`.
std::string mnist_data_dir(const colearn::test::TempDir& tmp) {
  const char* env = std::getenv("COLEARN_DATA_DIR");
  if (env && fs::exists(fs::path(env) / "mnist" / "train-images-idx3-ubyte")) return env;
  WARN("COLEARN_DATA_DIR has no MNIST: a synthetic MNIST-format set is used");
  colearn::test::write_synthetic_mnist(tmp.path() / "data" / "mnist", 600, 300, 28);
  return (tmp.path() / "data").string();
}

using colearn::test::summary_of;

struct Reuse {
  colearn::test::TempDir tmp;
  std::string data = mnist_data_dir(tmp);
  std::string experiment = tmp.write("exp.yaml", R"(defaults:
  - learner: sgd
  - dataset: mnist
name: reuse
seed: 3
learner:
  params: {hidden: [32]}
schedule:
  limit_train: 600
  limit_test: 300
  phases:
    - {phase: train, epochs: 2}
output: {plots: false}
)");

  CliRun colearn(std::vector<std::string> args) const {
    return run_colearn(args, {tmp.path(), {{"COLEARN_DATA_DIR", data}}});
  }
  /// A run of the experiment with `overrides`; REQUIREs it completed; its folder.
  fs::path run(std::vector<std::string> overrides = {}) const {
    std::vector<std::string> args = {"run", experiment, "--out", tmp.file("runs"), "--quiet"};
    args.insert(args.end(), overrides.begin(), overrides.end());
    const CliRun r = colearn(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return r.last_line();
  }
};

/// Every test_ and train_ final of the run equals the eval's metric of that name.
void require_same_metrics(const nlohmann::json& finals, const nlohmann::json& metrics, std::size_t expected) {
  std::size_t compared = 0;
  for (const auto& [name, value] : metrics.items()) {
    INFO(name);
    REQUIRE(finals.contains(name));
    CHECK(finals[name].get<double>() == value.get<double>());
    ++compared;
  }
  CHECK(compared == expected);
}

}  // namespace

TEST_CASE("a finished run keeps model.ckpt and colearn eval gives its final metrics bit for bit", "[reuse]") {
  const Reuse w;
  const fs::path run = w.run();
  CHECK(fs::exists(run / "model.ckpt"));
  CHECK_FALSE(fs::exists(run / "checkpoint.ckpt"));  // removed when the run completed
  const nlohmann::json finals = summary_of(run)["final"];
  REQUIRE(finals.contains("test_acc_output"));

  const CliRun eval = w.colearn({"eval", run.string()});
  INFO(eval.err);
  REQUIRE(eval.exit_code == 0);
  const fs::path folder = eval.last_line();
  CHECK(folder.parent_path() == run / "eval");
  const nlohmann::json summary = summary_of(folder);
  CHECK(summary["status"] == "completed");
  CHECK(summary["samples"]["test"] == 300);
  CHECK(summary["samples"]["train"] == 600);
  require_same_metrics(finals, summary["metrics"], 4);  // train/test accuracy and MSE of output
  CHECK(fs::exists(folder / "metrics.csv"));
  CHECK(fs::exists(folder / "report.html"));  // an evaluation's folder has its page, as a run's
  CHECK(fs::exists(folder / "config.yaml"));
  CHECK_THAT(eval.out, Contains("test_acc_output="));

  SECTION("overrides change the data evaluated on") {
    const CliRun fewer = w.colearn({"eval", run.string(), "schedule.limit_test=100", "evaluation.train_metrics=false"});
    INFO(fewer.err);
    REQUIRE(fewer.exit_code == 0);
    const nlohmann::json s = summary_of(fewer.last_line());
    CHECK(s["samples"]["test"] == 100);
    CHECK(s["metrics"].size() == 2);
    CHECK_FALSE(s["metrics"].contains("train_acc_output"));
  }
  SECTION("a bad override is a located error, and nothing is written") {
    const CliRun bad = w.colearn({"eval", run.string(), "schedule.limit_tset=100"});
    CHECK(bad.exit_code == 2);
    CHECK_THAT(bad.err, Contains("<command line>:1"));
    CHECK(std::distance(fs::directory_iterator(run / "eval"), fs::directory_iterator()) == 1);
  }
}

TEST_CASE("init_from a run with no training epochs gives that run's test metrics", "[reuse]") {
  const Reuse w;
  const fs::path source = w.run();
  const nlohmann::json finals = summary_of(source)["final"];
  // Another seed: the weights are the model's, not a seeded initialisation.
  const fs::path reused =
      w.run({"init_from=" + source.string(), "seed=11", "schedule.phases=[{phase: train, epochs: 0}]"});
  const nlohmann::json again = summary_of(reused)["final"];
  for (const char* name : {"test_acc_output", "test_mse_output", "train_acc_output", "train_mse_output"}) {
    INFO(name);
    CHECK(again[name].get<double>() == finals[name].get<double>());
  }
  CHECK(again["epochs_completed"] == 0);
  CHECK_THAT(slurp(reused / "metrics.csv"), Contains("\ninit_from,0,0,0,"));
  CHECK(fs::exists(reused / "model.ckpt"));

  SECTION("training on from the model starts where it ended") {
    const fs::path more = w.run({"init_from=" + source.string(), "schedule.phases=[{phase: train, epochs: 1}]"});
    const std::string csv = slurp(more / "metrics.csv");
    CHECK_THAT(csv, Contains("\ninit_from,0,0,0,"));
    CHECK_THAT(csv, Contains("\ntrain,1,1,600,"));
    CHECK(summary_of(more)["best"]["test_acc_output"].get<double>() >= finals["test_acc_output"].get<double>());
  }
}

TEST_CASE("init_from refuses another learner or hidden size and a missing folder at the key", "[reuse]") {
  const Reuse w;
  const fs::path source = w.run();
  const std::string from = "init_from=" + source.string();
  const auto validate = [&](std::vector<std::string> overrides) {
    std::vector<std::string> args = {"validate", w.experiment};
    args.insert(args.end(), overrides.begin(), overrides.end());
    return w.colearn(args);
  };
  SECTION("another hidden size: both sides named") {
    const CliRun r = validate({from, "learner.params.hidden=[16]"});
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains("<command line>:1") && Contains("init_from:") && Contains("784-32-10") &&
                          Contains("784-16-10"));
    // run refuses it the same way, before any folder exists
    const CliRun run = w.colearn({"run", w.experiment, "--out", w.tmp.file("refused"), from, "learner.params.hidden=[16]"});
    CHECK(run.exit_code == 2);
    CHECK(run.err == r.err);
    CHECK_FALSE(fs::exists(w.tmp.path() / "refused"));
  }
  SECTION("another learner plugin: both named") {
    const CliRun r = validate({from, "learner=collaborative", "schedule.phases=[{phase: pretrain, epochs: 1}]"});
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains("init_from:") && Contains("learner 'sgd'") && Contains("learner is 'collaborative'"));
  }
  SECTION("a missing folder, a folder without a model, located in the file") {
    CHECK_THAT(validate({"init_from=" + w.tmp.file("no-such-run")}).err,
               Contains("<command line>:1") && Contains("no such run folder or model file"));
    fs::create_directories(w.tmp.path() / "empty-run");
    const CliRun empty = validate({"init_from=" + w.tmp.file("empty-run")});
    CHECK(empty.exit_code == 2);
    CHECK_THAT(empty.err, Contains("has no model.ckpt"));
    const std::string in_file = w.tmp.write("from_file.yaml", "defaults: [exp]\ninit_from: no-such-run\n");
    const CliRun located = w.colearn({"validate", in_file});
    CHECK(located.exit_code == 2);
    CHECK_THAT(located.err, Contains("from_file.yaml:2:12: init_from:"));
  }
  SECTION("eval refuses a folder without a model") {
    const CliRun r = w.colearn({"eval", w.tmp.file("no-such-run")});
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains("no such run folder or model file"));
  }
}

TEST_CASE("control: init_from a run with no offline epochs tracks as that run did bit for bit", "[reuse]") {
  colearn::test::TempDir tmp;
  const std::string experiment = (fs::path(COLEARN_TEST_SOURCE_DIR) / "experiments/robot/offline_vs_online.yaml").string();
  const std::vector<std::string> small = {"control.collect.duration=1.5", "control.track.duration=1.0",
                                          "output.plots=false", "--out", tmp.file("runs"), "--quiet"};
  const auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"run", experiment};
    args.insert(args.end(), small.begin(), small.end());
    args.insert(args.end(), extra.begin(), extra.end());
    const CliRun r = run_colearn(args, {tmp.path(), {}});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return fs::path(r.last_line());
  };
  const fs::path source = run({"schedule.phases=[{phase: pretrain, epochs: 2}, {phase: finetune, epochs: 1}]"});
  REQUIRE(fs::exists(source / "model.ckpt"));
  const fs::path reused = run({"init_from=" + source.string(),
                               "schedule.phases=[{phase: pretrain, epochs: 0}, {phase: finetune, epochs: 0}]"});
  for (const char* file : {"robot_log.csv", "tracking_frozen.csv", "tracking_online.csv"}) {
    INFO(file);
    CHECK(slurp(reused / file) == slurp(source / file));
  }
  const nlohmann::json a = summary_of(source)["final"], b = summary_of(reused)["final"];
  for (const char* name : {"frozen_rms_error", "online_rms_error", "online_chatter_hf", "offline_test_mse_sub3"}) {
    INFO(name);
    CHECK(a[name].get<double>() == b[name].get<double>());
  }
  CHECK(b["offline_epochs_completed"] == 0);
  // Another hidden size is refused at the key before anything runs.
  const CliRun refused = run_colearn({"validate", experiment, "init_from=" + source.string(),
                                      "learner.params.hidden=[12, 24, 12]"},
                                     {tmp.path(), {}});
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, Contains("<command line>:1: init_from:") && Contains("hidden 12-24-24") &&
                              Contains("hidden 12-24-12"));
}

namespace {

/// The cells of `csv`'s first row whose first cells are `prefix` ("train,3,3,"), by column name.
std::map<std::string, std::string> row_of(const std::string& csv, const std::string& prefix) {
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  while (std::getline(lines, line)) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::map<std::string, std::string> row;
    std::istringstream names(header), cells(line);
    std::string name, cell;
    while (std::getline(names, name, ',') && std::getline(cells, cell, ',')) row[name] = cell;
    return row;
  }
  return {};
}

}  // namespace

TEST_CASE("init_from an unfinished run's checkpoint.ckpt starts from its weights as of then", "[reuse]") {
  const Reuse w;
  // Checkpoints only at epoch ends: the killed run's checkpoint holds the weights its last
  // epoch ended with, and metrics.csv that epoch's evaluation of them.
  const fs::path runs = w.tmp.path() / "killed";
  const auto process = colearn::test::start_colearn(
      {"run", w.experiment, "--out", runs.string(), "--quiet", "schedule.phases=[{phase: train, epochs: 1000}]",
       "output.checkpoint_seconds=0"},
      {w.tmp.path(), {{"COLEARN_DATA_DIR", w.data}}});
  fs::path source;
  REQUIRE(colearn::test::wait_until([&] {
    source = colearn::test::only_subfolder(runs);
    try {
      return !source.empty() && colearn::CheckpointReader::from_file((source / "checkpoint.ckpt").string())
                                        .get_ints("training.position")[1] >= 3;
    } catch (const std::exception&) {
      return false;
    }
  }));
  ::kill(process.pid, SIGKILL);
  colearn::test::finish_colearn(process);
  REQUIRE_FALSE(fs::exists(source / "model.ckpt"));
  const auto position =
      colearn::CheckpointReader::from_file((source / "checkpoint.ckpt").string()).get_ints("training.position");
  REQUIRE(position[2] == 1);  // at an epoch's end
  const std::map<std::string, std::string> then =
      row_of(slurp(source / "metrics.csv"), fmt::format("train,{},{},", position[1], position[1]));
  REQUIRE_FALSE(then.empty());

  for (const std::string& from : {source.string(), (source / "checkpoint.ckpt").string()}) {
    INFO(from);
    const fs::path reused = w.run({"init_from=" + from, "schedule.phases=[{phase: train, epochs: 0}]"});
    const std::map<std::string, std::string> start = row_of(slurp(reused / "metrics.csv"), "init_from,0,0,0,");
    for (const char* name : {"test_acc_output", "test_mse_output", "train_acc_output", "train_mse_output"}) {
      INFO(name);
      CHECK(start.at(name) == then.at(name));
    }
    CHECK_THAT(slurp(reused / "run.log"),
               Contains("(the checkpoint of an unfinished run: its weights as of when it was written)"));
  }
  // Another learner is refused at the key, as for a model file.
  const CliRun other = w.colearn({"validate", w.experiment, "init_from=" + source.string(), "learner=collaborative",
                                  "schedule.phases=[{phase: pretrain, epochs: 1}]"});
  CHECK(other.exit_code == 2);
  CHECK_THAT(other.err, Contains("<command line>:1: init_from:") && Contains("checkpoint.ckpt was trained by learner 'sgd'"));
  // eval takes a finished run's model only.
  CHECK_THAT(w.colearn({"eval", source.string()}).err, Contains("has no model.ckpt"));
}

TEST_CASE("colearn eval of a control run replays its tracking with model.ckpt: the run's tables and measures bit "
          "for bit",
          "[reuse][control]") {
  colearn::test::TempDir tmp;
  const std::string experiment = (fs::path(COLEARN_TEST_SOURCE_DIR) / "experiments/robot/offline_vs_online.yaml").string();
  const CliRun r = run_colearn({"run", experiment, "control.collect.duration=1.5", "control.track.duration=1.0",
                                "output.plots=false", "schedule.phases=[{phase: pretrain, epochs: 2}, {phase: finetune, "
                                "epochs: 1}]", "--out", tmp.file("runs"), "--quiet"},
                               {tmp.path(), {}});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const fs::path run = r.last_line();
  CHECK_THAT(slurp(run / "run.log"), Contains("trained model saved in model.ckpt (for init_from: and colearn eval)"));
  const nlohmann::json finals = summary_of(run)["final"];

  const CliRun eval = run_colearn({"eval", run.string()}, {tmp.path(), {}});
  INFO(eval.err);
  REQUIRE(eval.exit_code == 0);
  const fs::path folder = eval.last_line();
  CHECK(folder.parent_path() == run / "eval");
  for (const char* table : {"tracking_frozen.csv", "tracking_online.csv"}) {
    INFO(table);
    CHECK(slurp(folder / table) == slurp(run / table));
  }
  const nlohmann::json summary = summary_of(folder);
  CHECK(summary["task"] == "control");
  std::size_t compared = 0;
  for (const auto& [name, value] : summary["metrics"].items()) {
    INFO(name);
    REQUIRE(finals.contains(name));
    CHECK(value.get<double>() == finals[name].get<double>());
    ++compared;
  }
  CHECK(compared >= 9);  // per mode: rms, max, chatter d2, hf (and per joint); the ratio
  CHECK(summary["metrics"].contains("frozen_rms_error"));
  CHECK(summary["metrics"].contains("online_over_frozen_rms"));
  CHECK(summary["control"]["modes"]["frozen"].dump() == summary_of(run)["control"]["modes"]["frozen"].dump());
  CHECK_THAT(eval.out, Contains("frozen_rms_error="));

  SECTION("frozen only, where asked") {
    const CliRun frozen = run_colearn({"eval", run.string(), "control.track.modes=[frozen]"}, {tmp.path(), {}});
    INFO(frozen.err);
    REQUIRE(frozen.exit_code == 0);
    const nlohmann::json metrics = summary_of(frozen.last_line())["metrics"];
    CHECK(metrics["frozen_rms_error"].get<double>() == finals["frozen_rms_error"].get<double>());
    CHECK_FALSE(metrics.contains("online_rms_error"));
    CHECK_FALSE(fs::exists(fs::path(frozen.last_line()) / "tracking_online.csv"));
  }
  SECTION("another plant condition gives other numbers") {
    const CliRun noisy = run_colearn({"eval", run.string(), "plant.params.noise_q=0.001"}, {tmp.path(), {}});
    INFO(noisy.err);
    REQUIRE(noisy.exit_code == 0);
    CHECK(summary_of(noisy.last_line())["metrics"]["frozen_rms_error"].get<double>() !=
          finals["frozen_rms_error"].get<double>());
  }
}
