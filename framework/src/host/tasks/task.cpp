#include "host/tasks/task.hpp"

#include "host/config/node.hpp"
#include "host/run/plugins/memory_check.hpp"
#include "host/run/plugins/plugin_build.hpp"
#include "host/run/training/training_loop.hpp"

namespace colearn::host::tasks {

std::string section_text(const config::PluginChoice& choice) {
  return choice.section + "\n" + choice.plugin + "\n" + config::to_yaml(choice.params);
}

PluginPtr<Learner> validate_learner(const config::Experiment& experiment, ValidationContext& context) {
  const run::ResolvedPlugin learner =
      run::resolve_plugin(experiment.learner, PluginKind::Learner, context.registry, context.host);
  const config::Node* schedule = experiment.resolved.find("schedule");
  const config::Node* phases = schedule ? schedule->find("phases") : nullptr;
  if (!context.first_time(section_text(experiment.learner) + (phases ? config::to_yaml(*phases) : ""))) return nullptr;
  PluginPtr<Learner> made = run::create_plugin<Learner>(learner, experiment.learner, context.registry, context.host);
  run::check_schedule_phases(*made, experiment.schedule.phases);
  run::check_learner_memory(*made, run::shape_before_data(), experiment.learner, false);
  return made;
}

}  // namespace colearn::host::tasks
