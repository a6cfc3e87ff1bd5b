// The tasks there are: the one place a task is registered (registry.cpp).
#pragma once

#include <string>
#include <vector>

#include "host/config/experiment.hpp"
#include "host/tasks/task.hpp"

namespace colearn::host::tasks {

/// Every task, in the order listings show them.
const std::vector<const Task*>& all();

/// The task named `name`; throws colearn::Error listing the tasks if there is none
/// (parse_experiment has refused such a file already, with its location).
const Task& find(const std::string& name);

/// The schemas of all(), for config::parse_experiment.
const std::vector<config::TaskSchema>& schemas();

/// config::parse_experiment with every registered task.
config::Experiment parse_experiment(const config::Node& root, const std::string& file);

}  // namespace colearn::host::tasks
