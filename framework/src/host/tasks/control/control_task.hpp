// task: control — (i) data collection around C1 with the true Jacobian, (ii) offline
// training of the learner on that log (the supervised training loop: pretrain, finetune),
// (iii) closed-loop tracking of C1 per mode (frozen, online), (iv) tracking and
// chattering measures into summary.json, tracking CSVs and plots (SPEC.md 6, docs/robot.md).
// Everything robot-specific of the host lives in this folder.
#pragma once

#include "host/tasks/task.hpp"

namespace colearn::host::tasks {

const Task& control_task();

}  // namespace colearn::host::tasks
