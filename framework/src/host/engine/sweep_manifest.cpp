// manifest.json of a sweep: written before the first point, read by status and resume.
#include "host/engine/sweep_manifest.hpp"

#include <filesystem>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "colearn/error.hpp"
#include "host/base/bounded_json.hpp"
#include "host/base/folder_names.hpp"
#include "host/base/own_file_limits.hpp"
#include "host/base/own_files.hpp"
#include "host/config/limits.hpp"
#include "host/config/node.hpp"
#include "host/config/yaml_text.hpp"
#include "host/config/resolve.hpp"
#include "host/engine/runner.hpp"
#include "host/engine/sweep.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/files/run_state.hpp"
#include "host/tasks/registry.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

std::string text_hash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

std::string manifest_config_text(const config::Experiment& experiment, const PluginRegistry& registry) {
  // No launcher (a sweep started on Slurm may be resumed on the thread pool) and absolute
  // paths, so the text means the same wherever it is read from: run_config() writes it so.
  return config::to_yaml(run_config(experiment, registry));
}

std::string sweep_config_hash(const config::Experiment& experiment, const PluginRegistry& registry) {
  // Figures are drawn from the points' results and never change them: a sweep whose
  // figures were edited resumes.
  config::Node config = run_config(experiment, registry);
  config.erase("figures");
  return text_hash(config::to_yaml(config));
}

SweepManifest make_manifest(const config::Experiment& experiment, const PluginRegistry& registry,
                            const std::vector<SweepPoint>& points, const std::string& folder,
                            const SweepOrigin& origin) {
  SweepManifest m;
  m.folder = folder;
  m.name = experiment.name;
  m.origin = origin;
  m.config_hash = sweep_config_hash(experiment, registry);
  m.created = timestamp_iso8601();
  for (const auto& axis : experiment.sweep.grid) m.grid_keys.push_back(axis.first);
  for (std::size_t i = 0; i < points.size(); ++i) {
    ManifestPoint p;
    p.index = i;
    p.name = points[i].name;
    p.cell = points[i].cell;
    for (const auto& [key, value] : points[i].values) p.values[key] = config::flow_text(value);
    p.overrides = axis_overrides(experiment.overrides, points[i]);
    p.config = manifest_config_text(point_experiment(experiment, points[i]), registry);
    p.config_hash = text_hash(p.config);
    m.points.push_back(std::move(p));
  }
  return m;
}

void write_manifest(const SweepManifest& m) {
  nlohmann::json j;
  j["format"] = "colearn sweep manifest";
  j["version"] = SweepManifest::kVersion;
  j["name"] = m.name;
  j["created"] = m.created;
  j["origin"] = {{"file", m.origin.file}, {"overrides", m.origin.overrides}, {"multirun", m.origin.multirun}};
  j["config_hash"] = m.config_hash;
  j["grid"] = m.grid_keys;
  nlohmann::json points = nlohmann::json::array();
  for (const ManifestPoint& p : m.points)
    points.push_back({{"index", p.index},
                      {"name", p.name},
                      {"cell", p.cell},
                      {"values", p.values},
                      {"overrides", p.overrides},
                      {"config_hash", p.config_hash},
                      {"config", p.config}});
  j["points"] = points;
  write_file_atomic((fs::path(m.folder) / "manifest.json").string(), j.dump(1) + "\n");
}

namespace {

static_assert(base::limits::kMaxManifestValues >=
                  config::limits::kMaxSweepPoints * (10 + 2 * config::limits::kMaxSweepAxes) +
                      config::limits::kMaxOverrides + 100,
              "a manifest of the largest sweep must be readable");

/// Names a point's folder may not have: the sweep folder's own files and folders.
bool reserved_name(const std::string& name) {
  for (const char* own : {"attempts", "slurm", "manifest.json", "config.yaml", "sweep.log", "sweep.csv", "sweep.md"})
    if (name == own) return true;
  return false;
}

/// Typed fields of the manifest `j` read from `file`; a missing one is an error.
struct ManifestFields {
  const nlohmann::json& j;
  const std::string& file;

  const nlohmann::json& at(const nlohmann::json& object, const std::string& key, const std::string& where) const {
    if (!object.is_object() || !object.contains(key))
      throw Error(fmt::format("{}: {}/{}: missing (a damaged manifest)", file, where, key));
    return object[key];
  }
  std::string text(const nlohmann::json& object, const std::string& key, const std::string& where) const {
    const nlohmann::json& v = at(object, key, where);
    if (!v.is_string()) throw Error(fmt::format("{}: {}/{}: expected a string, got {}", file, where, key, v.type_name()));
    return v.get<std::string>();
  }
  std::vector<std::string> texts(const nlohmann::json& object, const std::string& key, const std::string& where) const {
    const nlohmann::json& v = at(object, key, where);
    if (!v.is_array()) throw Error(fmt::format("{}: {}/{}: expected a list of strings, got {}", file, where, key, v.type_name()));
    std::vector<std::string> out;
    for (const nlohmann::json& item : v) {
      if (!item.is_string())
        throw Error(fmt::format("{}: {}/{}: expected a list of strings, got a {} in it", file, where, key, item.type_name()));
      out.push_back(item.get<std::string>());
    }
    return out;
  }
};

ManifestPoint read_point(const ManifestFields& f, nlohmann::json& p, std::size_t position, std::size_t count) {
  const std::string where = fmt::format("/points/{}", position);
  if (!p.is_object()) throw Error(fmt::format("{}: {}: expected a point (an object), got {}", f.file, where, p.type_name()));
  ManifestPoint point;
  f.at(p, "index", where);
  point.index = static_cast<std::size_t>(
      base::json_count(f.j, where + "/index", f.file, 0, static_cast<std::int64_t>(count) - 1, 0));
  if (point.index != position)
    throw Error(fmt::format("{}: {}/index: expected {} (the points in order), got {}", f.file, where, position, point.index));
  point.name = f.text(p, "name", where);
  // The name becomes a folder inside the sweep folder: one plain component, as
  // sweep_points() makes them, and none of the sweep folder's own names.
  if (!base::is_plain_file_name(point.name) || base::folder_name_part(point.name, 120) != point.name || reserved_name(point.name))
    throw Error(fmt::format("{}: {}/name: '{}' is not the name of a point's folder (letters, digits and ._+=-~[]{{}}:@% only, "
                            "at most 120, not . or .. or one of the sweep folder's own names)",
                            f.file, where, config::limits::excerpt(point.name)));
  f.at(p, "cell", where);
  point.cell = static_cast<std::size_t>(
      base::json_count(f.j, where + "/cell", f.file, 0, config::limits::kMaxSweepPoints - 1, 0));
  const nlohmann::json& values = f.at(p, "values", where);
  if (!values.is_object()) throw Error(fmt::format("{}: {}/values: expected an object, got {}", f.file, where, values.type_name()));
  for (const auto& [key, value] : values.items()) {
    if (!value.is_string()) throw Error(fmt::format("{}: {}/values/{}: expected a string", f.file, where, key));
    point.values[key] = value.get<std::string>();
  }
  // A manifest written before the points kept their overrides has none: overrides.yaml
  // of such a point then holds the sweep's fixed ones only.
  if (p.contains("overrides")) point.overrides = f.texts(p, "overrides", where);
  point.config_hash = f.text(p, "config_hash", where);
  f.text(p, "config", where);  // checked, then moved: the largest text of a point is not copied
  point.config = std::move(p["config"].get_ref<std::string&>());
  return point;
}

}  // namespace

SweepManifest read_manifest(const std::string& folder) {
  const fs::path file = fs::path(absolute_folder(folder)) / "manifest.json";
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(file, ec)))
    throw Error(fmt::format("{}: no sweep manifest (manifest.json) here: not a sweep folder, or a sweep made by a "
                            "colearn that wrote none",
                            folder));
  nlohmann::json j = base::read_bounded_json(file, base::limits::kMaxManifestBytes, base::limits::kMaxManifestValues,
                                             base::limits::kMaxManifestDepth, "sweep manifest");
  const std::string name = file.string();
  if (base::json_string(j, "/format", name, "") != "colearn sweep manifest")
    throw Error(fmt::format("{}: not a colearn sweep manifest", name));
  const std::int64_t version = base::json_count(j, "/version", name, 0, 1 << 30, 0);
  if (version != SweepManifest::kVersion)
    throw Error(fmt::format("{}: manifest version {}; this colearn reads version {}", name, version,
                            SweepManifest::kVersion));
  const ManifestFields f{j, name};
  SweepManifest m;
  m.folder = file.parent_path().string();
  m.name = f.text(j, "name", "");
  m.created = base::json_string(j, "/created", name, "");
  const nlohmann::json& origin = f.at(j, "origin", "");
  m.origin.file = f.text(origin, "file", "/origin");
  m.origin.overrides = f.texts(origin, "overrides", "/origin");
  const nlohmann::json& multirun = f.at(origin, "multirun", "/origin");
  if (!multirun.is_boolean()) throw Error(fmt::format("{}: /origin/multirun: expected true or false", name));
  m.origin.multirun = multirun.get<bool>();
  m.config_hash = f.text(j, "config_hash", "");
  m.grid_keys = f.texts(j, "grid", "");
  nlohmann::json& points = j["points"];
  if (!points.is_array() || points.empty() || points.size() > config::limits::kMaxSweepPoints)
    throw Error(fmt::format("{}: /points: expected a list of 1 to {} points", name, config::limits::kMaxSweepPoints));
  std::set<std::string> names;
  for (std::size_t i = 0; i < points.size(); ++i) {
    m.points.push_back(read_point(f, points[i], i, points.size()));
    if (!names.insert(m.points.back().name).second)
      throw Error(fmt::format("{}: /points/{}/name: '{}' is the name of an earlier point too", name, i, m.points.back().name));
  }
  return m;
}

config::Experiment manifest_point_experiment(const SweepManifest& manifest, std::size_t index) {
  if (index >= manifest.points.size())
    throw Error(fmt::format("{}: no point {} (the sweep has {}, numbered 0 to {})", manifest.folder, index,
                            manifest.points.size(), manifest.points.size() - 1));
  const ManifestPoint& p = manifest.points[index];
  if (text_hash(p.config) != p.config_hash)
    throw Error(fmt::format("{}/manifest.json: the config of point {} does not match its hash (edited?)",
                            manifest.folder, index));
  const std::string origin = fmt::format("{}/manifest.json[point {}]", manifest.folder, index);
  const config::Node root = config::load_yaml_string(p.config, origin);
  config::Experiment experiment = tasks::parse_experiment(root, manifest.origin.file);
  experiment.resolved = root;
  experiment.overrides = fixed_overrides(manifest.origin.overrides);  // overrides.yaml as in-process points
  experiment.overrides.insert(experiment.overrides.end(), p.overrides.begin(), p.overrides.end());
  return experiment;
}

PointState point_state(const SweepManifest& manifest, const ManifestPoint& point) {
  PointState state;
  const fs::path folder = fs::path(manifest.folder) / point.name;
  std::error_code ec;
  const fs::file_status entry = fs::symlink_status(folder, ec);
  if (!fs::exists(entry)) {
    state.status = "pending";
    return state;
  }
  state.folder = folder.string();
  if (!fs::is_directory(entry)) {  // colearn makes folders there, never files or links
    state.status = "killed";
    state.message = fmt::format("{} is not a folder (a file or a symbolic link): not made by colearn", state.folder);
    return state;
  }
  if (!fs::exists(fs::symlink_status(folder / "summary.json", ec))) {
    // A folder without a summary: a run killed before it wrote one.
    state.status = "killed";
    state.message = "no summary.json: the process ended before writing it";
    return state;
  }
  try {
    const nlohmann::json summary = read_run_summary(state.folder);
    state.status = shown_status(summary, (folder / "summary.json").string(), &state.message);
    if (state.message.empty()) state.message = base::json_string(summary, "/message", (folder / "summary.json").string(), "");
  } catch (const Error& error) {
    // Unreadable (a FIFO, damaged, edited): what its process left is not known; resume
    // runs the point again, its folder kept aside.
    state.status = "killed";
    state.message = std::string("its summary cannot be read: ") + error.what();
  }
  return state;
}

}  // namespace colearn::host::run
