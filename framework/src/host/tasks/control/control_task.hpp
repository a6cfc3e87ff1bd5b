// The closed-loop control task (task: control): offline training on data collected from
// the plant, then tracking with frozen or online-updated weights (SPEC.md 6). Owned by the
// control-loop engineer; the runner dispatches `task: control` here.
#pragma once

#include "host/run/run_context.hpp"

namespace colearn::host::control {

/// Runs the experiment's control task in `ctx` (plugins from ctx.registry, files into
/// ctx.folder, results into ctx.summary). Returns normally when interrupted or diverged
/// (with ctx.summary.stop() called); throws colearn::Error on failure.
void run_control_task(run::RunContext& ctx);

}  // namespace colearn::host::control
