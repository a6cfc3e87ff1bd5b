// run.log: one line per event, "2026-01-02T10:11:12+0100 info  message".
#include "host/run/files/run_log.hpp"

#include <cerrno>
#include <cstring>

#include <unistd.h>

#include "colearn/error.hpp"
#include "host/run/files/run_folder.hpp"

namespace colearn::host::run {

RunLog::~RunLog() {
  if (file_) std::fclose(file_);
}

void RunLog::open(const std::string& path, bool echo) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (file_) std::fclose(file_);
  file_ = std::fopen(path.c_str(), "a");
  if (!file_) throw Error(fmt::format("cannot open the run log {}: {}", path, std::strerror(errno)));
  echo_ = echo;
}

void RunLog::info(const std::string& line) { write("info", line); }
void RunLog::warn(const std::string& line) { write("warn", line); }

void RunLog::write(const char* level, const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (file_) {
    fmt::print(file_, "{} {:<5} {}\n", timestamp_iso8601(), level, line);
    std::fflush(file_);  // a killed run still leaves its log
  }
  // On a terminal, first clear a progress line that may be drawn there.
  if (echo_)
    fmt::print(stderr, "{}colearn: {}{}\n", ::isatty(STDERR_FILENO) == 1 ? "\r\033[K" : "", std::strcmp(level, "warn") == 0 ? "warning: " : "", line);
}

}  // namespace colearn::host::run
