// The experiment file: composition (Hydra-style defaults), command-line overrides, and
// strict validation into a typed Experiment. The YAML reference is docs/experiments.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "colearn/params.hpp"
#include "colearn/plugin.hpp"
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
  Node resolved;  // the composed tree, overrides applied: written as config.yaml
};

/// Loads `path`, resolves its `defaults:` list (files relative to it, or `group: option`
/// choosing <experiments>/conf/<group>/<option>.yaml merged under key <group>), then
/// applies each override: `a.b.c=value` (value parsed as YAML) or `group=option`.
/// The result is the composed tree; nothing is validated yet beyond syntax.
Node compose(const std::string& path, const std::vector<std::string>& overrides);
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

/// One point of a sweep: the experiment root with grid values and seed substituted.
Node with_values(const Node& root, const std::vector<std::pair<std::string, Node>>& values);

}  // namespace colearn::host::config
