// Sweeps: a grid over dotted config keys times a list of seeds, one run folder per point
// inside a sweep folder, run on a pool of threads, summarised in sweep.csv and sweep.md.
#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "host/config/experiment.hpp"
#include "host/registry/registry.hpp"
#include "host/engine/runner.hpp"
#include "host/engine/sweep_manifest.hpp"

namespace colearn::host::run {

/// One point: its values (grid keys in file order, then "seed"), its folder name
/// ("003-learner.params.l0=0.01-seed=2") and its grid cell (index over the grid only).
struct SweepPoint {
  std::vector<std::pair<std::string, config::Node>> values;
  std::vector<std::size_t> value_index;  // per grid axis of `values`: which of its values
  std::string name;
  std::size_t cell = 0;
  std::string cell_label;  // "learner.params.l0=0.01" ("(all)" for a seeds-only sweep)
};

/// An axis value as tables and folder names show it: a scalar as written, a map or list as
/// one line of YAML.
std::string axis_value_text(const config::Node& node);

/// The `sweep.labels` name of value `value` of grid axis `axis`, or "" if it has none.
std::string axis_label(const config::Sweep& sweep, std::size_t axis, std::size_t value);

/// Expands the grid (first axis slowest) times the seeds (innermost).
std::vector<SweepPoint> sweep_points(const config::Experiment& experiment);

/// The overrides that make one point from the sweep's experiment file: the sweep's as typed,
/// a multirun one replaced by the point's value of it, then the point's other axis values
/// and its seed (Experiment::overrides, overrides.yaml of the point).
std::vector<std::string> point_overrides(const config::Experiment& experiment, const SweepPoint& point);
/// Its two parts: the overrides that set one value (the same for every point), and the
/// point's own (its axes' values as typed, and its seed), which its manifest entry keeps.
std::vector<std::string> fixed_overrides(const std::vector<std::string>& overrides);
std::vector<std::string> axis_overrides(const std::vector<std::string>& overrides, const SweepPoint& point);

/// The experiment of one point: grid values and seed substituted, `sweep:` removed,
/// parsed strictly.
config::Experiment point_experiment(const config::Experiment& experiment, const SweepPoint& point);

/// Runs every point into `<parent>/<stamp>-<name>-sweep/` with the launcher of
/// options.launcher or experiment.launcher (launchers/launcher.hpp): locally `jobs` at a
/// time, printing one line per finished point on stderr (unless quiet), or submitted to
/// Slurm. Writes manifest.json there before the first point (sweep_manifest.hpp), then,
/// once every point has ended, sweep.csv and sweep.md (printed too with --wait). With
/// --dry-run prints what the launcher would do and creates nothing. Returns the sweep
/// folder and the exit code (0, 1 if any point failed, 130 interrupted; 0 when submitted).
std::pair<std::string, int> run_sweep(const config::Experiment& experiment, const PluginRegistry& registry,
                                      const std::string& parent, const RunOptions& options,
                                      const SweepOrigin& origin);

/// `colearn sweep resume DIR [--launcher NAME]`: composes the sweep again from its manifest's origin and
/// refuses (colearn::Error) if its config hash changed; then runs every point that is not
/// completed or diverged (a killed, interrupted or preempted point with its checkpoint
/// continues from it, in its folder; another, e.g. a failed one, is moved into
/// DIR/attempts/ first and runs again; a point still running elsewhere is left alone) and
/// rewrites sweep.csv and sweep.md over all points. Prints DIR last; returns the exit code.
/// `launcher_overrides` (launcher.KEY=VALUE) change where and how the points run, never
/// what they compute. A point still queued in Slurm is left alone; one queued by a job
/// that has left the queue runs again.
int resume_sweep(const std::string& sweep_folder, const RunOptions& options,
                 const std::vector<std::string>& launcher_overrides = {});

/// What a finished point's folder says (status, final metrics, headline, warnings), as
/// if it had just run: how a launcher whose points ran elsewhere gets their results.
RunResult result_from_folder(const PointState& state);

/// Whether `point` continues from the checkpoint in its folder instead of running again:
/// its earlier attempt was killed, interrupted or preempted (or it is queued again after
/// one) and left a checkpoint, whole, written for the point's own config. `checkpoint`
/// (if given) gets that checkpoint.
bool continues_from_checkpoint(const ManifestPoint& point, const PointState& state,
                               std::optional<CheckpointReader>* checkpoint = nullptr);

/// Point `index` of the manifest, run in this process with `registry`: continued in its
/// folder from its checkpoint (continues_from_checkpoint), run into its folder when a
/// launcher made it at submission (queued), or else into a new folder of its name. What a
/// launcher runs for each point, here or on a cluster's node.
RunResult run_point(const SweepManifest& manifest, std::size_t index, const PluginRegistry& registry, bool console,
                    const std::atomic<bool>& interrupted);

/// `colearn run --manifest DIR --index I`: runs point I from its config in the manifest into
/// its folder in DIR (run_point: a killed, interrupted or preempted attempt with its
/// checkpoint continues; another, e.g. a failed one, is moved into DIR/attempts/ first; a
/// completed point is not run again). Prints the point's folder last; returns the exit code.
int run_manifest_point(const std::string& sweep_folder, std::size_t index, const RunOptions& options);

/// `colearn sweep status DIR`: every point with its status (completed, running, killed,
/// failed, interrupted, diverged, pending) and the counts, as Markdown.
std::string sweep_status(const std::string& sweep_folder);

}  // namespace colearn::host::run
