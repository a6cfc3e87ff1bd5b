// The typed Experiment, and parse_experiment(): a composed tree (compose.hpp) read strictly
// into it, every host section through the binder (bind.hpp). The YAML reference is
// docs/experiments.md.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "colearn/params.hpp"
#include "colearn/plugin.hpp"
#include "host/config/bind.hpp"
#include "host/config/figure_settings.hpp"
#include "host/config/launcher_settings.hpp"
#include "host/config/node.hpp"

namespace colearn::host::config {

struct Phase {
  std::string phase;  // a name from Learner::phases()
  int epochs = 1;
  SourceLocation where;
};

struct Schedule {
  bool shuffle = true;
  std::vector<Phase> phases;
  std::size_t limit_train = 0;  // use only the first N training samples (0: all)
  std::size_t limit_test = 0;   // use only the first N test samples (0: all)
};

struct Evaluation {
  bool train_metrics = true;  // evaluate on the training set after every epoch
  int every_epochs = 1;
};

struct Sweep {
  /// Grid axes in file order: dotted key and its values (each a config Node).
  std::vector<std::pair<std::string, std::vector<Node>>> grid;
  std::vector<std::uint64_t> seeds;  // empty: the experiment's seed only
  /// `sweep.labels`: names of an axis's values in folder names and tables, one per value
  /// (axes without labels show the value itself, or #N for a map or a list).
  std::map<std::string, std::vector<std::string>> labels;
  SourceLocation where;
  bool empty() const { return grid.empty() && seeds.empty(); }
};

struct Output {
  std::string dir = "runs";  // run folders go under here (relative to the working directory)
  bool plots = true;
  /// checkpoint.ckpt in the run folder (colearn resume): written at every epoch end, when
  /// interrupted, and every checkpoint_seconds in between (0: only then).
  bool checkpoint = true;
  double checkpoint_seconds = 60.0;
};

/// What the experiment file holds for one task (host/tasks/): its name and the top-level
/// sections it owns beyond the common ones. Data only, so that parsing needs no task code.
struct TaskSchema {
  std::string name;            // `task: NAME`
  bool needs_dataset = true;   // `dataset:` required (else optional)
  bool needs_phases = true;    // `schedule.phases` required (else optional)
  /// Required plugin sections ({plugin, params}) of the task and their kind: `plant:`.
  std::vector<std::pair<std::string, PluginKind>> plugin_sections;
  /// Map sections the task reads itself (in its validate()): `control:`.
  std::vector<std::string> settings_sections;
};

struct Experiment {
  std::string file;  // the experiment file as given
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  std::string task = "supervised";  // a registered task (host/tasks/registry.cpp)
  std::string data_dir;             // resolved: YAML data_dir, else $COLEARN_DATA_DIR, else <source>/data
  std::vector<std::string> plugin_path;  // extra plugin folders (YAML plugin_path), searched first
  /// `init_from:` a run folder or a model.ckpt file (absolute), "" when not given: the
  /// learner starts from that trained state instead of its seeded initialisation.
  std::string init_from;
  SourceLocation init_from_where;  // of the value, for the located errors
  PluginChoice dataset;
  PluginChoice learner;
  /// The task's plugin sections, by section name (TaskSchema::plugin_sections), each present.
  std::map<std::string, PluginChoice> task_plugins;
  /// The task's settings sections, by name (TaskSchema::settings_sections): a Map, or
  /// Null (located at the top of the file) when the file has none.
  std::map<std::string, Node> task_settings;
  Schedule schedule;
  Evaluation evaluation;
  Sweep sweep;
  Output output;
  LauncherSettings launcher;  // where a sweep's points run (host/config/launcher_settings.hpp)
  /// The study's figures (host/config/figure_settings.hpp), drawn when the run or sweep ends.
  std::vector<FigureSpec> figures;
  Node resolved;  // the composed tree, overrides applied: written as config.yaml
  /// The command-line overrides as typed (a sweep point: the sweep's, its axes' values in
  /// place of the multirun ones), for the run's record (overrides.yaml, its folder name).
  std::vector<std::string> overrides;

  /// The task's plugin section `name`; throws colearn::Error (a host bug) if the task has none.
  const PluginChoice& plugin_section(const std::string& name) const;
  /// The task's settings section `name`; throws colearn::Error (a host bug) if the task has none.
  const Node& settings(const std::string& name) const;
};

/// Strict validation of the host's own keys (unknown keys, types, ranges), each error a
/// LocatedError. `tasks`: the tasks there are (tasks::schemas()); the experiment's task
/// adds its own sections. Plugin params and task settings are kept as Nodes.
Experiment parse_experiment(const Node& root, const std::string& file, const std::vector<TaskSchema>& tasks);

}  // namespace colearn::host::config
