// The launchers by name.
#include "host/engine/launchers/launcher.hpp"

#include "host/engine/launchers/local.hpp"
#include "host/engine/launchers/slurm.hpp"

namespace colearn::host::run {

std::unique_ptr<Launcher> make_launcher(const std::string& name) {
  config::check_launcher_name(name, "launcher");
  if (name == "slurm") return std::make_unique<SlurmLauncher>();
  return std::make_unique<LocalLauncher>();
}

std::string launcher_name(const RunOptions& options, const config::LauncherSettings& settings) {
  return options.launcher.empty() ? settings.name : options.launcher;
}

}  // namespace colearn::host::run
