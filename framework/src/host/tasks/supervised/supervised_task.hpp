// task: supervised — a learner trained on a dataset per the schedule's phases, evaluated
// per epoch (run/training/training_loop.hpp), its weights saved.
#pragma once

#include "host/tasks/task.hpp"

namespace colearn::host::tasks {

const Task& supervised_task();

}  // namespace colearn::host::tasks
