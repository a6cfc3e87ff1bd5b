// Strict validation of the host's experiment keys (docs/experiments.md).
#include <catch2/catch.hpp>

#include <filesystem>

#include "config_test_helpers.hpp"
#include "host/config/yaml_text.hpp"
#include "host/config/compose.hpp"
#include "host/config/experiment.hpp"
#include "host/tasks/registry.hpp"
#include "host/paths.hpp"
#include "test_plugins.hpp"

using colearn::host::config::compose;
using colearn::host::config::Experiment;
using colearn::host::config::LocatedError;
using colearn::host::config::Node;
using colearn::host::tasks::parse_experiment;
using colearn::test::located_error;
using colearn::test::TempDir;

namespace {
const char* const kMinimal =
    "dataset:\n"
    "  plugin: idx\n"
    "learner:\n"
    "  plugin: collaborative\n"
    "schedule:\n"
    "  phases:\n"
    "    - {phase: pretrain, epochs: 10}\n";

// Writes `text` as exp.yaml in `tmp`, composes and parses it.
Experiment parse_text(const TempDir& tmp, const std::string& text, const std::vector<std::string>& overrides = {}) {
  const std::string file = tmp.write("exp.yaml", text);
  return parse_experiment(compose(file, overrides), file);
}

// Writes the minimal experiment as minimal.yaml and returns a first line including it, so a
// test's own keys merge over it (a second `learner:` in one file would be a duplicate key).
std::string minimal(const TempDir& tmp) {
  tmp.write("minimal.yaml", kMinimal);
  return "defaults: [minimal]\n";
}

LocatedError parse_error(const TempDir& tmp, const std::string& text) {
  return located_error([&] { parse_text(tmp, text); });
}
}  // namespace

TEST_CASE("experiment: a minimal supervised file gets every default", "[config][experiment]") {
  TempDir tmp;
  const Experiment exp = parse_text(tmp, kMinimal);
  CHECK(exp.file == tmp.file("exp.yaml"));
  CHECK(exp.name == "exp");
  CHECK(exp.description.empty());
  CHECK(exp.seed == 1);
  CHECK(exp.task == "supervised");
  CHECK(exp.data_dir == colearn::host::default_data_dir());
  CHECK(exp.plugin_path.empty());
  CHECK(exp.dataset.plugin == "idx");
  CHECK(exp.dataset.section == "dataset");
  CHECK(exp.dataset.params.is_null());
  CHECK(exp.learner.plugin == "collaborative");
  CHECK(exp.learner.where.str() == tmp.file("exp.yaml") + ":4:3");
  CHECK(exp.task_plugins.empty());
  CHECK(exp.schedule.shuffle);
  CHECK(exp.schedule.limit_train == 0);
  CHECK(exp.schedule.limit_test == 0);
  REQUIRE(exp.schedule.phases.size() == 1);
  CHECK(exp.schedule.phases[0].phase == "pretrain");
  CHECK(exp.schedule.phases[0].epochs == 10);
  CHECK(exp.evaluation.train_metrics);
  CHECK(exp.evaluation.every_epochs == 1);
  CHECK(exp.output.dir == "runs");
  CHECK(exp.output.plots);
  CHECK(exp.sweep.empty());
  CHECK(exp.resolved.find_path("learner.plugin")->as_string() == "collaborative");
}

TEST_CASE("experiment: every host key is read", "[config][experiment]") {
  TempDir tmp;
  // The folders must exist (a data_dir or plugin_path that does not is refused).
  std::filesystem::create_directories(tmp.path() / "cache");
  std::filesystem::create_directories(tmp.path() / "plugins");
  const Experiment exp = parse_text(tmp, minimal(tmp) +
                                             "name: paper-table-1\n"
                                             "description: MNIST, three hidden layers\n"
                                             "seed: 42\n"
                                             "data_dir: ./sub/../cache\n"
                                             "plugin_path: [plugins, /usr/lib]\n"
                                             "evaluation: {train_metrics: false, every_epochs: 2}\n"
                                             "output: {dir: out, plots: false}\n"
                                             "learner: {params: {hidden: [150, 100, 50]}}\n"
                                             "schedule: {shuffle: false, limit_train: 600, limit_test: 100}\n"
                                             "sweep:\n"
                                             "  grid:\n"
                                             "    learner.params.hidden: [[150], [150, 100]]\n"
                                             "    seed: [1, 2]\n"
                                             "  seeds: [1, 2, 3]\n");
  CHECK(exp.name == "paper-table-1");
  CHECK(exp.description == "MNIST, three hidden layers");
  CHECK(exp.seed == 42);
  CHECK(exp.data_dir == (tmp.path() / "cache").string());  // relative to the file's folder
  REQUIRE(exp.plugin_path.size() == 2);
  CHECK(exp.plugin_path[0] == tmp.file("plugins"));
  CHECK(exp.plugin_path[1] == "/usr/lib");
  CHECK_FALSE(exp.evaluation.train_metrics);
  CHECK(exp.evaluation.every_epochs == 2);
  CHECK(exp.output.dir == "out");
  CHECK_FALSE(exp.output.plots);
  CHECK(exp.learner.params.find("hidden")->items.size() == 3);
  CHECK_FALSE(exp.schedule.shuffle);
  CHECK(exp.schedule.limit_train == 600);
  CHECK(exp.schedule.limit_test == 100);
  REQUIRE(exp.sweep.grid.size() == 2);
  CHECK(exp.sweep.grid[0].first == "learner.params.hidden");
  CHECK(exp.sweep.grid[0].second.size() == 2);
  CHECK(exp.sweep.grid[0].second[1].items.size() == 2);
  CHECK(exp.sweep.seeds == std::vector<std::uint64_t>{1, 2, 3});
}

TEST_CASE("experiment: a data_dir from the command line is relative to the working directory",
          "[config][experiment]") {
  TempDir tmp;
  const std::filesystem::path here = std::filesystem::current_path();
  std::filesystem::current_path(tmp.path());
  std::filesystem::create_directories("somewhere");
  const Experiment exp = parse_text(tmp, kMinimal, {"data_dir=somewhere"});
  std::filesystem::current_path(here);
  CHECK(exp.data_dir == (std::filesystem::canonical(tmp.path()) / "somewhere").string());
}

TEST_CASE("experiment: unknown keys are located and get a suggestion", "[config][experiment]") {
  TempDir tmp;
  const std::string file = tmp.file("exp.yaml");
  const LocatedError top = parse_error(tmp, minimal(tmp) + "lerner: {plugin: x}\n");
  CHECK(top.where().str() == file + ":2:1");
  CHECK_THAT(top.message(), Catch::StartsWith("unknown key 'lerner'; did you mean 'learner'?; known: name, "));

  const LocatedError nested = parse_error(tmp, minimal(tmp) + "evaluation: {every_epoch: 2}\n");
  CHECK(nested.where().str() == file + ":2:14");
  CHECK(nested.message() == "evaluation: unknown key 'every_epoch'; did you mean 'every_epochs'?; known: train_metrics, "
                           "every_epochs");

  const LocatedError far = parse_error(tmp, minimal(tmp) + "zzz: 1\n");
  CHECK_THAT(far.message(), Catch::StartsWith("unknown key 'zzz'; known: name, description, seed"));

  const LocatedError phase = parse_error(tmp,
                                         "dataset: {plugin: idx}\nlearner: {plugin: c}\n"
                                         "schedule:\n  phases:\n    - {phase: a, epoch: 2}\n");
  CHECK(phase.where().str() == file + ":5:18");
  CHECK(phase.message() == "schedule.phases[0]: unknown key 'epoch'; did you mean 'epochs'?; known: phase, epochs");
}

TEST_CASE("experiment: wrong types name the key and what was expected", "[config][experiment]") {
  TempDir tmp;
  const std::string file = tmp.file("exp.yaml");
  const LocatedError seed = parse_error(tmp, minimal(tmp) + "seed: abc\n");
  CHECK(seed.where().str() == file + ":2:7");
  CHECK(seed.message() == "seed: expected an integer, got 'abc'");
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "schedule: {shuffle: yes}\n"),
                    Catch::EndsWith("schedule.shuffle: expected true or false, got 'yes'"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "learner: [a]\n"),
                    Catch::Contains("learner: expected a map of parameters (known: plugin, params), got a list"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "learner: {params: 3}\n"),
                    Catch::Contains("learner.params: expected a map of parameters, got '3'"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "name: [a]\n"),
                    Catch::Contains("name: expected a string, got a list"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "plugin_path: lib\n"),
                    Catch::Contains("plugin_path: expected a list, got"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "schedule: {phases: [train]}\n"),
                    Catch::Contains("schedule.phases[0]: expected a map {phase: NAME, epochs: N}, got 'train'"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "schedule: {phases: [{phase: a, epochs: 1.5}]}\n"),
                    Catch::Contains("schedule.phases[0].epochs: expected an integer"));
}

TEST_CASE("experiment: out-of-range values are rejected", "[config][experiment]") {
  TempDir tmp;
  const std::string file = tmp.file("exp.yaml");
  const LocatedError seed = parse_error(tmp, minimal(tmp) + "seed: -1\n");
  CHECK(seed.where().str() == file + ":2:7");
  CHECK(seed.message() == "seed: expected an integer in [0, inf), got -1");
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "evaluation: {every_epochs: 0}\n"),
                    Catch::Contains("evaluation.every_epochs: expected an integer in [1, inf), got 0"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "schedule: {limit_train: -5}\n"),
                    Catch::Contains("schedule.limit_train: expected an integer in [0, inf), got -5"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "schedule: {phases: [{phase: a, epochs: -1}]}\n"),
                    Catch::Contains("schedule.phases[0].epochs: expected an integer in [0, inf), got -1"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "schedule: {phases: []}\n"),
                    Catch::Contains("schedule.phases: expected a non-empty list"));
  const LocatedError task = parse_error(tmp, minimal(tmp) + "task: supervized\n");
  CHECK(task.message() == "task: expected supervised or control, got 'supervized'; did you mean 'supervised'?");
}

TEST_CASE("experiment: missing required keys are reported", "[config][experiment]") {
  TempDir tmp;
  const std::string file = tmp.file("exp.yaml");
  const LocatedError learner =
      parse_error(tmp, "dataset: {plugin: idx}\nschedule: {phases: [{phase: a, epochs: 1}]}\n");
  CHECK(learner.where().str() == file + ":1:1");
  CHECK_THAT(learner.message(), Catch::StartsWith("missing required key 'learner'"));
  CHECK_THROWS_WITH(parse_text(tmp, "learner: {plugin: c}\nschedule: {phases: [{phase: a}]}\n"),
                    Catch::Contains("missing required key 'dataset'"));
  CHECK_THROWS_WITH(parse_text(tmp, "dataset: {plugin: idx}\nlearner: {plugin: c}\n"),
                    Catch::Contains("missing required key 'schedule'"));
  CHECK_THROWS_WITH(parse_text(tmp, "dataset: {plugin: idx}\nlearner: {plugin: c}\nschedule: {shuffle: true}\n"),
                    Catch::Contains("schedule: missing required key 'phases'"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "schedule: {phases: [{epochs: 3}]}\n"),
                    Catch::Contains("schedule.phases[0]: missing required key 'phase'"));
  const LocatedError no_plugin = parse_error(tmp, "dataset: {params: {}}\nlearner: {plugin: c}\n");
  CHECK(no_plugin.message() == "dataset: missing required key 'plugin' (the name of the dataset plugin to use)");
}

TEST_CASE("experiment: task control needs a plant and owns the control section", "[config][experiment]") {
  TempDir tmp;
  const Experiment control = parse_text(tmp,
                                        "task: control\nlearner: {plugin: collaborative}\n"
                                        "plant: {plugin: ur5e, params: {dt: 0.01}}\n"
                                        "control: {gain: 2.0, trajectory: {radius: 0.1}}\n");
  CHECK(control.task == "control");
  REQUIRE(control.task_plugins.count("plant") == 1);
  CHECK(control.plugin_section("plant").plugin == "ur5e");
  CHECK(control.plugin_section("plant").section == "plant");
  CHECK(control.plugin_section("plant").kind == colearn::PluginKind::Plant);
  CHECK(control.settings("control").find_path("trajectory.radius")->as_double() == 0.1);
  CHECK(control.dataset.plugin.empty());
  CHECK(control.schedule.phases.empty());

  CHECK_THROWS_WITH(parse_text(tmp, "task: control\nlearner: {plugin: collaborative}\n"),
                    Catch::Contains("missing required key 'plant'"));
  const LocatedError stray = parse_error(tmp, minimal(tmp) + "control: {gain: 1}\n");
  CHECK(stray.where().str() == tmp.file("exp.yaml") + ":2:1");
  CHECK_THAT(stray.message(), Catch::Contains("control: only used with task: control"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "plant: {plugin: ur5e}\n"),
                    Catch::Contains("plant: only used with task: control"));
}

TEST_CASE("experiment: sweep grid keys must exist in the composed config", "[config][experiment]") {
  TempDir tmp;
  const std::string file = tmp.file("exp.yaml");
  const LocatedError typo = parse_error(tmp, minimal(tmp) +
                                                 "learner: {params: {l0: 0.01}}\n"
                                                 "sweep:\n  grid:\n    learner.params.lo: [0.01, 0.05]\n");
  CHECK(typo.where().str() == file + ":5:5");
  CHECK_THAT(typo.message(), Catch::StartsWith("sweep.grid: 'learner.params.lo' is not a key of the composed config; "
                                               "did you mean 'learner.params.l0'?"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "sweep: {grid: {seed: [1, 2]}}\n"),
                    Catch::Contains("use sweep.seeds"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "sweep: {grid: {learner.plugin: []}}\n"),
                    Catch::Contains("sweep.grid.learner.plugin: expected a non-empty list of values"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "sweep: {seeds: [1, -2]}\n"),
                    Catch::Contains("sweep.seeds[1]: expected a list of integers in [0, inf), got -2"));
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "sweep: {grids: {}}\n"),
                    Catch::Contains("sweep: unknown key 'grids'; did you mean 'grid'?"));
  // A key added by an override can be swept.
  const Experiment ok = parse_text(tmp, minimal(tmp) + "sweep: {grid: {learner.params.l0: [0.1]}}\n",
                                   {"learner.params.l0=0.01"});
  CHECK(ok.sweep.grid.size() == 1);
}

TEST_CASE("experiment: the repository's experiment files pass the host's validation", "[config][experiment]") {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(COLEARN_TEST_SOURCE_DIR) / "experiments";
  std::size_t checked = 0;
  if (fs::is_directory(root)) {
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      const fs::path& path = entry.path();
      if (path.extension() != ".yaml") continue;
      if (path.lexically_relative(root).begin()->string() == "conf") continue;  // group options, not experiments
      // Other YAML lives there too (report reference tables): an experiment names a learner
      // or composes one through defaults.
      const Node raw = colearn::host::config::load_yaml_file(path.string());
      if (!raw.find("learner") && !raw.find("defaults")) continue;
      INFO(path.string());
      CHECK_NOTHROW(parse_experiment(compose(path.string(), {}), path.string()));
      ++checked;
    }
  }
  if (checked == 0) WARN("no experiment files under " << root.string());
}

TEST_CASE("experiment: figures name real axes and values, each kind its own keys", "[config][experiment][figures]") {
  TempDir tmp;
  const std::string file = tmp.file("exp.yaml");
  const std::string sweep = "learner: {params: {hidden_activation: sigmoid, l0: 0.01}}\n"
                            "sweep:\n"
                            "  grid:\n"
                            "    learner.params.hidden_activation: [sigmoid, tanh]\n"
                            "    learner.params.l0: [0.01, 0.05, 0.1]\n"
                            "  seeds: [1, 2, 3]\n"
                            "  labels: {learner.params.l0: [small, medium, large]}\n";
  const auto with = [&](const std::string& figures) { return minimal(tmp) + sweep + "figures:\n" + figures; };

  const Experiment ok = parse_text(tmp, with("  - {name: share, measures: [test_acc_collab], log_y: true, lines: [0.001]}\n"
                                             "  - name: trace\n"
                                             "    kind: trace\n"
                                             "    select: {learner.params.l0: [small, 0.1], seed: 2}\n"
                                             "    panels: [{table: metrics.csv, column: test_acc_collab}]\n"));
  REQUIRE(ok.figures.size() == 2);
  CHECK(ok.figures[0].kind == "cells");
  CHECK(ok.figures[0].lines == std::vector<double>{0.001});
  CHECK(ok.figures[1].select[0].second == std::vector<std::string>{"small", "0.1"});
  CHECK(ok.figures[1].panels[0].title == "metrics.csv: test_acc_collab");
  CHECK_FALSE(ok.figures[1].per_run());

  const LocatedError axis = parse_error(tmp, with("  - {name: a, measures: [m], select: {learner.params.lo: 0.01}}\n"));
  CHECK(axis.where().str() == file + ":10:39");
  CHECK_THAT(axis.message(), Catch::Contains("figures[0].select: 'learner.params.lo' is not an axis of the sweep; did "
                                             "you mean 'learner.params.l0'?"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a, measures: [m], select: {learner.params.l0: huge}}\n")),
                    Catch::Contains("figures[0].select.learner.params.l0: 'huge' is not a value of this axis; its "
                                    "values: 0.01, small, 0.05, medium, 0.1, large"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a, measures: [m], select: {seed: 1}}\n")),
                    Catch::Contains("a cells figure shows the mean over the seeds; select no seed"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a}\n")), Catch::Contains("missing required key 'measures'"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {measures: [m]}\n")), Catch::Contains("missing required key 'name'"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a, measures: [m]}\n  - {name: a, measures: [n]}\n")),
                    Catch::Contains("figures[1]: a second figure named 'a'"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a, measure: [m]}\n")),
                    Catch::Contains("figures[0]: unknown key 'measure'; did you mean 'measures'?"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a, kind: bars, measures: [m]}\n")),
                    Catch::Contains("figures[0].kind") && Catch::Contains("cells, trace"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: ../a, measures: [m]}\n")),
                    Catch::Contains("figures[0].name: expected letters, digits"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a, kind: trace, measures: [m], panels: [{table: t.csv, column: c}]}\n")),
                    Catch::Contains("figures[0].measures: only a cells figure has measures"));
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a, kind: trace, panels: [{table: t.csv}]}\n")),
                    Catch::Contains("figures[0].panels[0]") && Catch::Contains("column"));
  // A trace draws one curve per run it selects: 18 are too many...
  CHECK_THROWS_WITH(parse_text(tmp, with("  - {name: a, kind: trace, select: {seed: [1, 2, 3]},"
                                         " panels: [{table: t.csv, column: c}]}\n")),
                    Catch::Contains("at most 12; its select leaves 18 runs"));
  // ... while a trace without select is each run's own figure, drawn in its folder.
  const Experiment per_run = parse_text(tmp, with("  - {name: a, kind: trace, panels: [{table: t.csv, column: c}]}\n"));
  CHECK(per_run.figures[0].per_run());
  // Without a sweep there is nothing to select.
  CHECK_THROWS_WITH(parse_text(tmp, minimal(tmp) + "figures: [{name: a, measures: [m], select: {seed: 1}}]\n"),
                    Catch::Contains("this experiment has no sweep, so nothing to select from"));
}
