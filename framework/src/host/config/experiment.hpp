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
};

struct Experiment {
  std::string file;  // the experiment file as given
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  std::string task = "supervised";  // supervised | control
  std::string data_dir;             // resolved: YAML data_dir, else $COLEARN_DATA_DIR, else <source>/data
  std::vector<std::string> plugin_path;  // extra plugin folders (YAML plugin_path), searched first
  PluginChoice dataset;
  PluginChoice learner;
  std::optional<PluginChoice> plant;  // task: control
  Node control;                       // task: control; validated by the control loop
  Schedule schedule;
  Evaluation evaluation;
  Sweep sweep;
  Output output;
  LauncherSettings launcher;  // where a sweep's points run (host/config/launcher_settings.hpp)
  Node resolved;  // the composed tree, overrides applied: written as config.yaml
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

/// Strict validation of the host's own keys (unknown keys, types, ranges), each error a
/// LocatedError. Plugin params are kept as Nodes for build_params.
Experiment parse_experiment(const Node& root, const std::string& file);

/// Validates `params` (a Map or Null) against `specs`: unknown keys (listing the known
/// ones), wrong types and out-of-range values are LocatedErrors; missing ones get their
/// defaults. Activation-typed params are built through `registry`.
/// `section` is the dotted prefix used in messages ("learner.params").
Params build_params(const ParamSpecs& specs, const Node& params, const std::string& section,
                    const PluginRegistry& registry, const HostContext& context);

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
