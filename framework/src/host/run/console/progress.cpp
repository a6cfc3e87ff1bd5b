// The terminal progress line. Formats into a fixed buffer: no allocation while training.
#include "host/run/console/progress.hpp"

#include <cstdio>

#include <unistd.h>

namespace colearn::host::run {

namespace {
constexpr std::chrono::milliseconds kRedrawInterval{200};  // ~5 redraws a second at most
}

Progress::Progress(bool enabled) : active_(enabled && ::isatty(STDERR_FILENO) == 1) {}

void Progress::start(std::string label, std::size_t total, std::string unit) {
  label_ = std::move(label);
  unit_ = std::move(unit);
  total_ = total;
  done_ = 0;
  calls_ = 0;
  started_ = std::chrono::steady_clock::now();
  last_draw_ = started_;  // first drawn after one interval: short stretches stay silent
}

void Progress::maybe_draw() {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < kRedrawInterval) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - started_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  const double eta = rate > 0 && total_ > done_ ? static_cast<double>(total_ - done_) / rate : 0.0;
  char line[200];
  std::snprintf(line, sizeof line, "\r\033[K%s  %zu/%zu %s  %.0f %s/s  ETA %dm%02ds", label_.c_str(), done_, total_,
                unit_.c_str(), rate, unit_.c_str(), static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
  std::fputs(line, stderr);
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::finish() {
  if (active_ && drawn_) {
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
  }
  drawn_ = false;
}

}  // namespace colearn::host::run
