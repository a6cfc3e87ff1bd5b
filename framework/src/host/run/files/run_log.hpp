// run.log of one run: timestamped info/warn lines, optionally echoed to stderr.
// Thread safe (a sweep runs several runs at once, each with its own RunLog).
#pragma once

#include <cstdio>
#include <mutex>
#include <string>

#include <fmt/format.h>

namespace colearn::host::run {

class RunLog {
 public:
  RunLog() = default;  // logs nowhere until open()
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  /// Appends to `path` (created); `echo`: also print lines to stderr ("colearn: ...").
  /// Throws colearn::Error if the file cannot be opened.
  void open(const std::string& path, bool echo);
  void set_echo(bool echo) { echo_ = echo; }

  void info(const std::string& line);
  void warn(const std::string& line);

  template <class... Args>
  void info(fmt::format_string<Args...> f, Args&&... args) {
    info(fmt::format(f, std::forward<Args>(args)...));
  }
  template <class... Args>
  void warn(fmt::format_string<Args...> f, Args&&... args) {
    warn(fmt::format(f, std::forward<Args>(args)...));
  }

 private:
  void write(const char* level, const std::string& line);
  std::mutex mutex_;
  std::FILE* file_ = nullptr;
  bool echo_ = false;
};

}  // namespace colearn::host::run
