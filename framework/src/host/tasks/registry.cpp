#include "host/tasks/registry.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "colearn/error.hpp"
#include "host/tasks/control/control_task.hpp"
#include "host/tasks/supervised/supervised_task.hpp"

namespace colearn::host::tasks {

const std::vector<const Task*>& all() {
  // One line per task.
  static const std::vector<const Task*> tasks{
      &supervised_task(),
      &control_task(),
  };
  return tasks;
}

const Task& find(const std::string& name) {
  std::vector<std::string> names;
  for (const Task* task : all()) {
    if (task->schema().name == name) return *task;
    names.push_back(task->schema().name);
  }
  throw Error(fmt::format("unknown task '{}'; the tasks are: {}", name, fmt::join(names, ", ")));
}

const std::vector<config::TaskSchema>& schemas() {
  static const std::vector<config::TaskSchema> list = [] {
    std::vector<config::TaskSchema> out;
    for (const Task* task : all()) out.push_back(task->schema());
    return out;
  }();
  return list;
}

config::Experiment parse_experiment(const config::Node& root, const std::string& file) {
  return config::parse_experiment(root, file, schemas());
}

}  // namespace colearn::host::tasks
