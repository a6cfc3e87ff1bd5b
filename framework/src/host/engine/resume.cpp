// colearn resume: a run continues from its checkpoint, in its own folder.
#include "host/engine/resume.hpp"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "colearn/error.hpp"
#include "host/run/console/interrupt.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/files/run_state.hpp"
#include "host/run/state/run_checkpoint.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

namespace {

/// The status a reader sees in `folder`'s summary.json ("" if it has none or it is unreadable).
std::string folder_status(const fs::path& folder) {
  std::ifstream in(folder / "summary.json");
  if (!in) return "";
  try {
    nlohmann::json summary;
    in >> summary;
    return shown_status(summary);
  } catch (const nlohmann::json::exception&) {
    return "";
  }
}

}  // namespace

bool resumable(const std::string& folder, std::string* why) {
  const fs::path path(folder);
  std::error_code ec;
  const std::string status = folder_status(path);
  const auto no = [&](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  if (!fs::is_directory(path, ec)) return no(fmt::format("{}: not a folder", folder));
  if (status.empty()) return no(fmt::format("{}: not a run folder (no readable summary.json)", folder));
  if (status == "completed" || status == "diverged")
    return no(fmt::format("{}: the run is {}, there is nothing to resume", folder, status));
  if (status == "running") return no(fmt::format("{}: the run is still running (its process is alive)", folder));
  if (!fs::exists(path / kCheckpointFileName, ec))
    return no(fmt::format("{}: the run is {} but has no {} (checkpoints off, or a learner or plant that cannot "
                          "save its state), so it cannot be resumed; run it again",
                          folder, status, kCheckpointFileName));
  return true;
}

RunResult resume_in_folder(const std::string& folder, bool console, const std::atomic<bool>& interrupted) {
  const std::string absolute = absolute_folder(folder);
  std::string why;
  if (!resumable(absolute, &why)) throw Error(why);
  const CheckpointReader checkpoint = CheckpointReader::from_file((fs::path(absolute) / kCheckpointFileName).string());
  const config::Experiment experiment = checkpoint_experiment(checkpoint);
  PluginRegistry registry;
  scan_plugins(experiment, registry);
  validate_experiment(experiment, registry);
  return run_in_folder(experiment, registry, absolute, console, interrupted, &checkpoint);
}

int resume_run(const std::string& folder, const RunOptions& options) {
  install_interrupt_handlers();
  const RunResult result = resume_in_folder(folder, !options.quiet, interrupt_flag());
  if (options.quiet)
    for (const std::string& warning : result.warnings) fmt::print(stderr, "colearn: warning: {}\n", warning);
  if (result.status == RunStatus::Interrupted || result.status == RunStatus::Preempted)
    fmt::print(stderr, "colearn: {}\n", result.message);
  else if (result.status != RunStatus::Completed)
    fmt::print(stderr, "colearn: error: {}\n", result.message);
  fmt::print("{}\n", result.folder);
  std::fflush(stdout);
  return exit_code(result);
}

}  // namespace colearn::host::run
