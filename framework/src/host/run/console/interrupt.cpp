// SIGINT/SIGTERM/SIGUSR1: the first one requests a clean stop, a second one exits at once.
#include "host/run/console/interrupt.hpp"

#include <csignal>

#include <unistd.h>

namespace colearn::host::run {

namespace {
std::atomic<bool> g_interrupted{false};
std::atomic<bool> g_preempted{false};

extern "C" void on_interrupt_signal(int signal) {
  if (signal == SIGUSR1) g_preempted.store(true);
  if (g_interrupted.exchange(true)) {
    if (signal == SIGUSR1) return;  // a repeated notice is not a request to quit now
    // Only async-signal-safe calls here.
    static const char message[] = "\ncolearn: interrupted again, exiting now\n";
    (void)!::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(kInterruptedExitCode);
  }
}
}  // namespace

std::atomic<bool>& interrupt_flag() { return g_interrupted; }

bool preempt_requested() { return g_preempted.load(); }

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = &on_interrupt_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
  ::sigaction(SIGUSR1, &action, nullptr);
}

}  // namespace colearn::host::run
