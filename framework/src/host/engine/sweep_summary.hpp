// The end of a sweep: sweep.csv and sweep.md over its cells, its declared figures, its
// results page, and its outcome on the console and in sweep.log. Used by sweep.cpp only.
#pragma once

#include <vector>

#include "host/config/experiment.hpp"
#include "host/engine/runner.hpp"
#include "host/engine/sweep.hpp"
#include "host/engine/sweep_manifest.hpp"
#include "host/registry/registry.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/files/run_log.hpp"

namespace colearn::host::run {

/// What the points of one sweep share while they run and are summarised.
struct SweepRun {
  const config::Experiment& experiment;  // the sweep's own (grid, labels, name)
  const PluginRegistry& registry;
  const SweepManifest& manifest;
  RunFolder folder;
  RunLog& log;
};

/// sweep.csv and sweep.md over every point, its figures, its page, the outcome on the
/// console and in sweep.log; returns the exit code (0, 1 if a point failed, 130 interrupted,
/// 75 preempted).
int finish_sweep(const SweepRun& s, const std::vector<SweepPoint>& points, const std::vector<RunResult>& results,
                 const RunOptions& options);

}  // namespace colearn::host::run
