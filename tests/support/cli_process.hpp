// Test helper: runs the built `colearn` binary as a user would, in a chosen working
// directory and with chosen environment variables, stdout and stderr captured.
//
//     colearn::test::CliRun r = colearn::test::run_colearn({"run", "exp.yaml"}, {tmp.path(), {{"COLEARN_DATA_DIR", d}}});
//     REQUIRE(r.exit_code == 0);  r.last_line() is the run folder
//     auto p = colearn::test::start_colearn({...});  ::kill(p.pid, SIGKILL);  finish_colearn(p)
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "colearn/error.hpp"

extern char** environ;

namespace colearn::test {

inline const std::string& colearn_binary() {
  static const std::string path = std::string(COLEARN_TEST_BUILD_DIR) + "/bin/colearn";
  return path;
}

struct CliOptions {
  std::filesystem::path cwd;                 // "" = the test's own working directory
  std::map<std::string, std::string> env;    // set (or replaced) in the child's environment
};

struct CliRun {
  int exit_code = -1;  // 128 + signal if killed
  std::string out, err;
  /// Last non-empty line of stdout: the run (or sweep) folder.
  std::string last_line() const {
    std::istringstream lines(out);
    std::string line, last;
    while (std::getline(lines, line))
      if (!line.empty()) last = line;
    return last;
  }
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A colearn process started by start_colearn(), still running until finish_colearn().
struct CliProcess {
  pid_t pid = 0;
  std::string out_file, err_file;
};

/// Starts colearn with `args` and returns at once (to signal it: ::kill(p.pid, SIGKILL)).
/// Output goes through temporary files (no pipe can fill up); the child's working
/// directory is set with a spawn action.
inline CliProcess start_colearn(const std::vector<std::string>& args, const CliOptions& options = {}) {
  namespace fs = std::filesystem;
  static int counter = 0;
  const fs::path scratch = fs::temp_directory_path() / ("colearn-cli-" + std::to_string(::getpid()) + "-" +
                                                        std::to_string(++counter));
  CliProcess process;
  process.out_file = scratch.string() + ".out";
  process.err_file = scratch.string() + ".err";

  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    const std::string key = entry.substr(0, entry.find('='));
    if (!options.env.count(key)) env_text.push_back(entry);
  }
  for (const auto& [key, value] : options.env) env_text.push_back(key + "=" + value);
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);

  std::vector<std::string> argv_text{colearn_binary()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);

  // glibc's addchdir_np changes the child's directory only, not the test's.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, process.out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, process.err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  if (!options.cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, options.cwd.c_str());
  const int rc = posix_spawn(&process.pid, colearn_binary().c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error("start_colearn: cannot start " + colearn_binary());
  return process;
}

/// Waits for a process of start_colearn() and collects its exit code and output.
inline CliRun finish_colearn(const CliProcess& process) {
  int status = 0;
  if (::waitpid(process.pid, &status, 0) != process.pid) throw Error("finish_colearn: waitpid failed");
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(process.out_file);
  r.err = slurp(process.err_file);
  std::error_code ignored;
  std::filesystem::remove(process.out_file, ignored);
  std::filesystem::remove(process.err_file, ignored);
  return r;
}

/// Runs colearn with `args` to completion.
inline CliRun run_colearn(const std::vector<std::string>& args, const CliOptions& options = {}) {
  return finish_colearn(start_colearn(args, options));
}

}  // namespace colearn::test
