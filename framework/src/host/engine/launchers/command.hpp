// External commands (sbatch, scontrol, squeue) run without a shell: the arguments go to
// the program as they are, so no value needs quoting and none is ever interpreted.
#pragma once

#include <string>
#include <vector>

namespace colearn::host::run {

struct CommandResult {
  int exit_code = -1;  // 128 + signal if the program was killed
  std::string out, err;
};

/// Runs `argv` (argv[0] looked up on PATH) to completion with posix_spawnp, stdin from
/// /dev/null, stdout and stderr captured. Throws colearn::Error when the program cannot be
/// started: "sbatch: not found on PATH (what)" with `what_for` saying why it is needed.
CommandResult run_command(const std::vector<std::string>& argv, const std::string& what_for);

/// `argv` as one shell-quoted line, for messages and for the script's comments.
std::string shell_line(const std::vector<std::string>& argv);

/// `text` as one shell word: unchanged if it is made of safe characters, else in single
/// quotes (a quote inside written '\'').
std::string shell_quote(const std::string& text);

}  // namespace colearn::host::run
