// The sweep manifest (manifest.json in a sweep folder), written before any point runs:
// how the sweep was asked for (file, overrides, -m), the hash of its resolved config, and
// every point with its index, folder name, values, resolved config and that config's
// hash. `colearn sweep status` and `colearn sweep resume` read it, and so does a launcher
// that runs one point elsewhere (`colearn run --manifest DIR --index I`): a point's config
// is in the manifest, so nothing is composed again to run it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "host/config/experiment.hpp"
#include "host/registry/registry.hpp"

namespace colearn::host::run {

struct SweepPoint;

/// How the sweep was started: enough to compose it again (to check that it did not change).
struct SweepOrigin {
  std::string file;                    // absolute
  std::vector<std::string> overrides;  // as given
  bool multirun = false;
};

struct ManifestPoint {
  std::size_t index = 0;      // 0-based, the order of sweep_points()
  std::string name;           // folder name inside the sweep folder, "003-learner.params.l0=0.01-seed=2"
  std::size_t cell = 0;       // grid cell
  std::map<std::string, std::string> values;  // grid key (and "seed") -> value on one line
  std::vector<std::string> overrides;          // its axis overrides as typed (axis_overrides)
  std::string config;         // resolved YAML of the point (plugin defaults written, paths absolute)
  std::string config_hash;
};

struct SweepManifest {
  static constexpr int kVersion = 1;
  std::string folder;         // the sweep folder (absolute)
  std::string name;           // the experiment's name
  SweepOrigin origin;
  std::string config_hash;    // of the whole sweep's resolved config
  std::string created;        // ISO 8601
  std::vector<std::string> grid_keys;
  std::vector<ManifestPoint> points;
};

/// 64-bit FNV-1a of `text`, as 16 hex digits: the config hashes of a manifest.
std::string text_hash(const std::string& text);

/// The resolved config of a sweep (or of a point) as the manifest holds it and hashes it:
/// every default written and every path absolute (run_config()).
std::string manifest_config_text(const config::Experiment& experiment, const PluginRegistry& registry);

/// The hash a sweep's manifest keeps of its experiment (a resume refuses another): its
/// manifest_config_text without `figures:`, which draw the results but never change them.
std::string sweep_config_hash(const config::Experiment& experiment, const PluginRegistry& registry);

/// The manifest of `experiment`'s sweep into `folder` (points from sweep_points()).
SweepManifest make_manifest(const config::Experiment& experiment, const PluginRegistry& registry,
                            const std::vector<SweepPoint>& points, const std::string& folder,
                            const SweepOrigin& origin);

/// Atomic write of `<manifest.folder>/manifest.json`.
void write_manifest(const SweepManifest& manifest);

/// Reads `<folder>/manifest.json`; throws colearn::Error naming the file if it is missing
/// or not a manifest of this version.
SweepManifest read_manifest(const std::string& folder);

/// The experiment of point `index` from its config in the manifest, as the sweep ran it.
config::Experiment manifest_point_experiment(const SweepManifest& manifest, std::size_t index);

/// Where a point stands, from its folder: "pending" (no folder yet), "running", "killed"
/// (its process is gone), or the status in its summary.json.
struct PointState {
  std::string status;
  std::string message;
  std::string folder;  // absolute; "" if pending
};
PointState point_state(const SweepManifest& manifest, const ManifestPoint& point);

}  // namespace colearn::host::run
