// The experiment file: composition (Hydra-style defaults), command-line overrides, and
// strict validation into a typed Experiment. The YAML reference is docs/experiments.md.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "colearn/params.hpp"
#include "colearn/plugin.hpp"
#include "host/config/launcher_settings.hpp"
#include "host/config/node.hpp"

namespace colearn::host {
class PluginRegistry;
}

namespace colearn::host::config {

/// `dataset:`, `learner:`, `plant:` sections: which plugin and its (unvalidated) params.
struct PluginChoice {
  std::string plugin;
  Node params;           // Map or Null; validated against the plugin's specs by build_params
  SourceLocation where;         // of the section
  SourceLocation plugin_where;  // of the plugin name (a file, or the command line that set it)
  std::string section;          // "learner"
  PluginKind kind = PluginKind::Learner;
};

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
  Node resolved;  // the composed tree, overrides applied: written as config.yaml

  /// The task's plugin section `name`; throws colearn::Error (a host bug) if the task has none.
  const PluginChoice& plugin_section(const std::string& name) const;
  /// The task's settings section `name`; throws colearn::Error (a host bug) if the task has none.
  const Node& settings(const std::string& name) const;
};

/// How compose() reads the overrides.
struct ComposeOptions {
  /// Hydra's --multirun: an override with several values (`key=a,b,c`, `key=range(1,6)`)
  /// becomes a sweep axis (`seed` a list of sweep seeds; a group a list of its options).
  /// Without it such an override is an error that says so.
  bool multirun = false;
  /// argv index of the first override, for "<command line>:N" locations.
  int first_override_index = 1;
};

/// Loads `path`, resolves its `defaults:` list (files relative to it, or `group: option`
/// choosing <experiments>/conf/<group>/<option>.yaml merged under key <group>), then
/// applies each override in order: `a.b.c=value` (value parsed as YAML; sets the key,
/// creating it if needed), `group=option`, `+key=value` (adds a key, refusing one that
/// exists; `+group=option` adds a group), `++key=value` (adds or sets), `~key` or
/// `~key=value` (deletes the key; with a value, only if it has that value).
/// The result is the composed tree; nothing is validated yet beyond syntax.
Node compose(const std::string& path, const std::vector<std::string>& overrides);
Node compose(const std::string& path, const std::vector<std::string>& overrides, const ComposeOptions& options);
/// Same, with override i located as "<command line>:<first_override_index + i>" (the CLI
/// passes the argv index of the first override; the two-argument form counts from 1).
Node compose(const std::string& path, const std::vector<std::string>& overrides, int first_override_index);

/// The overrides applied to an already composed tree (a run's resolved config, for
/// `colearn eval`), as compose() applies them: GROUP=OPTION (a key naming a folder of the
/// conf folders of `origin_file`, the experiment the tree was composed from) replaces the
/// section by that option's file; other overrides set, add or delete keys. Override i is
/// located as "<command line>:<first_override_index + i>". One value per override.
Node apply_overrides(Node root, const std::string& origin_file, const std::vector<std::string>& overrides,
                     int first_override_index);

/// Strict validation of the host's own keys (unknown keys, types, ranges), each error a
/// LocatedError. `tasks`: the tasks there are (tasks::schemas()); the experiment's task
/// adds its own sections. Plugin params and task settings are kept as Nodes.
Experiment parse_experiment(const Node& root, const std::string& file, const std::vector<TaskSchema>& tasks);

/// Validates `params` (a Map or Null) against `specs`: unknown keys (listing the known
/// ones), wrong types and out-of-range values are LocatedErrors; missing ones get their
/// defaults. Activation-typed params are built through `registry`.
/// `section` is the dotted prefix used in messages ("learner.params").
Params build_params(const ParamSpecs& specs, const Node& params, const std::string& section,
                    const PluginRegistry& registry, const HostContext& context);

/// `{plugin: NAME, params: {...}}` at `node`, named `section` in messages ("learner",
/// "control.controller"); the params are kept as a Node for build_params.
PluginChoice read_plugin_choice(const Node& node, const std::string& section, PluginKind kind);

/// A host section read as a plugin's params are (the same FILE:LINE:COL messages,
/// did-you-mean and listing of the known keys): `specs` declare its keys, dotted names
/// nesting; `structured` top keys of the section (lists of maps, maps of lists) are
/// accepted and left to the caller. `node` null or Null: every default. The host's
/// sections are declared in host_sections.hpp.
Params read_section(const ParamSpecs& specs, const Node* node, const std::string& section,
                    const std::vector<std::string>& structured = {});

/// Whether the file (or the command line) set `name`, rather than its default.
bool was_given(const Params& params, const std::string& name);

/// A plugin's own ConfigError (a rule across parameters) located at the YAML that set the
/// parameter (from Params::source), else at `fallback`: "exp.yaml:9:5: learner.params.x: expected ...".
LocatedError locate_config_error(const ConfigError& error, const Params& params, const std::string& section,
                                 const SourceLocation& fallback);

/// The values of a multirun override: "a,b,c" (commas outside brackets, braces and
/// quotes) or range(START, STOP[, STEP]) as Python's (STOP excluded); nothing for a single
/// value (also when a part is empty: "a,,b"). Throws colearn::Error for a malformed range.
std::optional<std::vector<std::string>> sweep_values(const std::string& value);

/// One point of a sweep: the experiment root with grid values and seed substituted.
Node with_values(const Node& root, const std::vector<std::pair<std::string, Node>>& values);

}  // namespace colearn::host::config
