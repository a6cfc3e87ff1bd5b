// Sweeps: a grid over dotted config keys times a list of seeds, one run folder per point
// inside a sweep folder, run on a pool of threads, summarised in sweep.csv and sweep.md.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "host/config/experiment.hpp"
#include "host/plugin/registry.hpp"
#include "host/engine/runner.hpp"

namespace colearn::host::run {

/// One point: its values (grid keys in file order, then "seed"), its folder name
/// ("003-learner.params.l0=0.01-seed=2") and its grid cell (index over the grid only).
struct SweepPoint {
  std::vector<std::pair<std::string, config::Node>> values;
  std::string name;
  std::size_t cell = 0;
  std::string cell_label;  // "learner.params.l0=0.01" ("(all)" for a seeds-only sweep)
};

/// The `sweep.labels` name of value `value` of grid axis `axis`, or "" if it has none.
std::string axis_label(const config::Sweep& sweep, std::size_t axis, std::size_t value);

/// Expands the grid (first axis slowest) times the seeds (innermost).
std::vector<SweepPoint> sweep_points(const config::Experiment& experiment);

/// The experiment of one point: grid values and seed substituted, `sweep:` removed,
/// parsed strictly.
config::Experiment point_experiment(const config::Experiment& experiment, const SweepPoint& point);

/// Runs every point into `<parent>/<stamp>-<name>-sweep/`, `jobs` at a time, printing one
/// line per finished point on stderr (unless quiet); writes sweep.csv and sweep.md there.
/// Returns the sweep folder and the exit code (0, 1 if any point failed, 130 interrupted).
std::pair<std::string, int> run_sweep(const config::Experiment& experiment, const PluginRegistry& registry,
                                      const std::string& parent, const RunOptions& options);

}  // namespace colearn::host::run
