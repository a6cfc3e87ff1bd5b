// The fully resolved configuration: the composed tree with every plugin default written
// out, so that a run's config.yaml says everything the run used and reruns as it is.
#pragma once

#include "host/config/experiment.hpp"

namespace colearn::host {
class PluginRegistry;
}

namespace colearn::host::config {

/// `experiment.resolved` with, in each plugin section (dataset, learner, plant), every
/// declared parameter that was not set added with its default, and every activation
/// parameter written as {name: X, ...} with its own defaults when that activation plugin
/// takes parameters. Sections whose plugin is not in `registry` are left as they are (the
/// run refuses them anyway). Running the result gives the same run.
Node with_plugin_defaults(const Experiment& experiment, const PluginRegistry& registry);

/// `node` on one line in YAML flow style: `0.5`, `[150, 100]`, `{phase: train, epochs: 5}`
/// (strings quoted only where they were quoted). For tables and messages.
std::string flow_text(const Node& node);

/// A parameter value as a config node (reals in their shortest exact form, ".inf").
Node param_value_node(const ParamValue& value, const ParamSpec& spec);

}  // namespace colearn::host::config
