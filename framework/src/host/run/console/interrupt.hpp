// SIGINT / SIGTERM handling: the first signal sets a flag the loops poll (finish the
// current sample, write a checkpoint and everything else, status "interrupted", exit code
// 130); a second one exits at once. SIGUSR1 (what Slurm sends before it preempts or ends
// a job, `--signal=USR1@60`) stops the same way but as "preempted", exit code 75: the
// checkpoint is there to resume from (colearn resume, or colearn run --manifest again).
#pragma once

#include <atomic>

namespace colearn::host::run {

/// The process-wide interrupt flag (set by the handler; tests may set it directly).
std::atomic<bool>& interrupt_flag();

/// Whether the interrupt came from SIGUSR1 (a preemption notice).
bool preempt_requested();

/// Installs the handlers for SIGINT, SIGTERM and SIGUSR1 (idempotent).
void install_interrupt_handlers();

/// Exit code of an interrupted run (128 + SIGINT).
constexpr int kInterruptedExitCode = 130;
/// Exit code of a preempted run (EX_TEMPFAIL of sysexits.h: try again, it will resume).
constexpr int kPreemptedExitCode = 75;

}  // namespace colearn::host::run
