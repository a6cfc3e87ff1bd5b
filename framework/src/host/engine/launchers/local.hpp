// The local launcher: a pool of -j N threads in this process, one point at a time each.
#pragma once

#include "host/engine/launchers/launcher.hpp"

namespace colearn::host::run {

class LocalLauncher final : public Launcher {
 public:
  /// Runs every point of `todo` here and returns true: the results are complete.
  bool launch(const SweepLaunch& sweep, const std::vector<std::size_t>& todo, std::vector<RunResult>& results) override;
  std::string describe(const SweepLaunch& sweep, const std::vector<std::size_t>& todo) override;
};

}  // namespace colearn::host::run
