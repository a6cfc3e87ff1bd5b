// SIGINT / SIGTERM handling: the first signal sets a flag the loops poll (finish the
// current sample, write everything, status "interrupted", exit code 130); a second one
// exits at once.
#pragma once

#include <atomic>

namespace colearn::host::run {

/// The process-wide interrupt flag (set by the handler; tests may set it directly).
std::atomic<bool>& interrupt_flag();

/// Installs the handlers for SIGINT and SIGTERM (idempotent).
void install_interrupt_handlers();

/// Exit code of an interrupted run (128 + SIGINT).
constexpr int kInterruptedExitCode = 130;

}  // namespace colearn::host::run
