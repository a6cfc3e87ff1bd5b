// Sweeps: expansion of grid x seeds, running and resuming the points with a launcher,
// status; the end of a sweep (tables, figures, page) is sweep_summary.cpp.
#include "host/engine/sweep.hpp"
#include "host/engine/runner.hpp"
#include "host/engine/resume.hpp"
#include "host/engine/sweep_summary.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <atomic>
#include <mutex>
#include <optional>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "colearn/error.hpp"
#include "host/base/folder_names.hpp"
#include "host/config/limits.hpp"
#include "host/config/compose.hpp"
#include "host/config/node.hpp"
#include "host/config/yaml_text.hpp"
#include "host/config/resolve.hpp"
#include "host/run/console/interrupt.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/files/run_log.hpp"
#include "host/run/files/run_state.hpp"
#include "host/run/state/checkpoint_values.hpp"
#include "host/run/state/run_checkpoint.hpp"
#include "host/engine/launchers/launcher.hpp"
#include "host/engine/launchers/slurm.hpp"
#include "host/tasks/registry.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

std::string axis_value_text(const config::Node& node) {
  if (node.is_scalar()) return node.scalar;
  std::string text = config::to_yaml(node);
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

namespace {

config::Node seed_node(std::uint64_t seed, const config::SourceLocation& where) {
  config::Node node;
  node.kind = config::Node::Kind::Scalar;
  node.scalar = std::to_string(seed);
  node.where = where;
  return node;
}

}  // namespace

std::string axis_label(const config::Sweep& sweep, std::size_t axis, std::size_t value) {
  const auto it = sweep.labels.find(sweep.grid[axis].first);
  return it == sweep.labels.end() || value >= it->second.size() ? std::string() : it->second[value];
}

std::vector<SweepPoint> sweep_points(const config::Experiment& experiment) {
  const auto& grid = experiment.sweep.grid;
  const bool seed_axis = !experiment.sweep.seeds.empty();
  const std::vector<std::uint64_t> seeds = seed_axis ? experiment.sweep.seeds : std::vector<std::uint64_t>{experiment.seed};
  // parse_experiment refused larger sweeps; an Experiment made in code is checked here,
  // before anything is allocated for its points.
  std::size_t cells = 1;
  for (const auto& axis : grid) {
    if (axis.second.empty() || axis.second.size() > config::limits::kMaxSweepPoints / cells)
      throw Error(fmt::format("sweep: more than {} points, or an empty axis ({})", config::limits::kMaxSweepPoints,
                              config::limits::excerpt(axis.first)));
    cells *= axis.second.size();
  }
  if (seeds.size() > config::limits::kMaxSweepPoints / cells)
    throw Error(fmt::format("sweep: more than {} points", config::limits::kMaxSweepPoints));
  const std::size_t total = cells * seeds.size();
  const int width = std::max<int>(3, static_cast<int>(std::to_string(total).size()));

  std::vector<SweepPoint> points;
  points.reserve(total);
  for (std::size_t cell = 0; cell < cells; ++cell) {
    // Mixed radix, last axis fastest: the grid in reading order.
    std::vector<std::size_t> index(grid.size());
    std::size_t rest = cell;
    for (std::size_t k = grid.size(); k-- > 0;) {
      index[k] = rest % grid[k].second.size();
      rest /= grid[k].second.size();
    }
    std::vector<std::string> parts, short_parts;
    std::vector<std::pair<std::string, config::Node>> values;
    for (std::size_t k = 0; k < grid.size(); ++k) {
      const config::Node& v = grid[k].second[index[k]];
      values.emplace_back(grid[k].first, v);
      const std::string label = axis_label(experiment.sweep, k, index[k]);
      parts.push_back(grid[k].first + "=" + (label.empty() ? axis_value_text(v) : label));
      // A map or list value without a label is named by its position in the axis in folder
      // names (its text is in the point's config.yaml and the sweep table).
      short_parts.push_back(grid[k].first + "=" +
                            (!label.empty() ? label : v.is_scalar() ? v.scalar : fmt::format("#{}", index[k] + 1)));
    }
    const std::string cell_label = parts.empty() ? "(all)" : fmt::format("{}", fmt::join(parts, " "));
    for (std::uint64_t seed : seeds) {
      SweepPoint point;
      point.values = values;
      point.value_index = index;
      point.cell = cell;
      point.cell_label = cell_label;
      std::vector<std::string> name_parts = short_parts;
      if (seed_axis) {
        point.values.emplace_back("seed", seed_node(seed, experiment.sweep.where));
        name_parts.push_back(fmt::format("seed={}", seed));
      }
      point.name = base::folder_name_part(
          fmt::format("{:0{}}-{}", points.size() + 1, width, fmt::join(name_parts, "-")), 120);
      points.push_back(std::move(point));
    }
  }
  return points;
}

namespace {

/// "key" of an override as typed ("+a.b=1" -> "a.b").
std::string override_key(const std::string& text) {
  const std::size_t start = text.rfind("++", 0) == 0 ? 2 : (text[0] == '+' || text[0] == '~') ? 1 : 0;
  return text.substr(start, text.find('=') - start);
}

}  // namespace

namespace {

/// The overrides as typed: those that set one value (`fixed`), and the multirun ones'
/// values as typed, by key.
struct TypedOverrides {
  std::vector<std::string> fixed;
  std::map<std::string, std::vector<std::string>> multirun;
};

TypedOverrides typed_overrides(const std::vector<std::string>& overrides) {
  TypedOverrides typed;
  for (const std::string& text : overrides) {
    const std::size_t eq = text.find('=');
    std::optional<std::vector<std::string>> values;
    if (eq != std::string::npos) {
      try {
        values = config::sweep_values(text.substr(eq + 1));
      } catch (const Error&) {
      }
    }
    if (values)
      typed.multirun[override_key(text)] = *values;
    else
      typed.fixed.push_back(text);
  }
  return typed;
}

}  // namespace

std::vector<std::string> fixed_overrides(const std::vector<std::string>& overrides) {
  return typed_overrides(overrides).fixed;
}

std::vector<std::string> axis_overrides(const std::vector<std::string>& overrides, const SweepPoint& point) {
  // Each multirun override replaced by the point's value of it (as typed: a group axis names
  // its option); an axis of the file's sweep.grid adds its value.
  const std::map<std::string, std::vector<std::string>> typed_values = typed_overrides(overrides).multirun;
  std::vector<std::string> out;
  for (std::size_t k = 0; k < point.values.size(); ++k) {
    const auto& [key, value] = point.values[k];
    const auto typed = typed_values.find(key);
    const bool grid_axis = k < point.value_index.size();
    if (typed != typed_values.end() && grid_axis && point.value_index[k] < typed->second.size())
      out.push_back(key + "=" + typed->second[point.value_index[k]]);
    else
      out.push_back(key + "=" + config::flow_text(value));
  }
  return out;
}

std::vector<std::string> point_overrides(const config::Experiment& experiment, const SweepPoint& point) {
  std::vector<std::string> out = fixed_overrides(experiment.overrides);
  for (std::string& o : axis_overrides(experiment.overrides, point)) out.push_back(std::move(o));
  return out;
}

config::Experiment point_experiment(const config::Experiment& experiment, const SweepPoint& point) {
  // The root without its `sweep:` (which may hold thousands of values) and its `launcher:`
  // (where the points run, not what they compute), and of its `figures:` only those of each
  // run (the sweep's are drawn across the points): copied per point.
  const config::Node& resolved = experiment.resolved;
  config::Node base;
  base.kind = resolved.kind;
  base.where = resolved.where;
  base.scalar = resolved.scalar;
  base.quoted = resolved.quoted;
  base.items = resolved.items;
  for (std::size_t i = 0; i < resolved.entries.size(); ++i) {
    const std::string& key = resolved.entries[i].first;
    if (key == "sweep" || key == "launcher") continue;
    if (key == "figures") {
      config::Node own = resolved.entries[i].second;
      own.items.clear();
      for (std::size_t f = 0; f < experiment.figures.size(); ++f)
        if (experiment.figures[f].per_run() && f < resolved.entries[i].second.items.size())
          own.items.push_back(resolved.entries[i].second.items[f]);
      if (own.items.empty()) continue;
      base.entries.emplace_back(key, std::move(own));
      base.key_where.push_back(i < resolved.key_where.size() ? resolved.key_where[i] : resolved.where);
      continue;
    }
    base.entries.push_back(resolved.entries[i]);
    base.key_where.push_back(i < resolved.key_where.size() ? resolved.key_where[i] : resolved.where);
  }
  config::Node root = config::with_values(base, point.values);
  config::Experiment parsed = tasks::parse_experiment(root, experiment.file);
  parsed.resolved = root;
  parsed.overrides = point_overrides(experiment, point);
  return parsed;
}

namespace {

/// Moves a point's earlier folder (killed, failed, interrupted) into <sweep>/attempts/, so
/// that the point runs again under its own name and nothing is overwritten.
void set_aside(const SweepManifest& manifest, const PointState& state) {
  if (state.folder.empty()) return;
  const fs::path attempts = fs::path(manifest.folder) / "attempts";
  std::error_code ec;
  const fs::file_status entry = fs::symlink_status(attempts, ec);
  if (fs::exists(entry) && !fs::is_directory(entry))
    throw Error(fmt::format("{} is not a folder (a file or a symbolic link): colearn keeps earlier attempts of "
                            "points there; move it away",
                            attempts.string()));
  fs::create_directories(attempts);
  const std::string name = fs::path(state.folder).filename().string();
  for (int n = 1;; ++n) {
    const fs::path target = attempts / fmt::format("{}-{}", name, n);
    if (fs::exists(fs::symlink_status(target, ec))) continue;
    fs::rename(state.folder, target, ec);
    if (ec) throw Error(fmt::format("cannot move {} aside to {}: {}", state.folder, target.string(), ec.message()));
    return;
  }
}

/// A point is done when it completed or diverged (a result, not a failure).
bool is_done(const std::string& status) { return status == "completed" || status == "diverged"; }

/// The sweep's experiment composed again as it was started, checked against the manifest.
config::Experiment recomposed(const SweepManifest& manifest, PluginRegistry& registry) {
  config::ComposeOptions options;
  options.multirun = manifest.origin.multirun;
  const config::Node root = config::compose(manifest.origin.file, manifest.origin.overrides, options);
  config::Experiment experiment = tasks::parse_experiment(root, manifest.origin.file);
  scan_plugins(experiment, registry);
  validate_experiment(experiment, registry);
  const std::string now = sweep_config_hash(experiment, registry);
  if (now != manifest.config_hash)
    throw Error(fmt::format("{}: the experiment changed since this sweep started: {} with its overrides now "
                            "composes to another configuration (config hash {} at the start, {} now); a resumed "
                            "sweep would mix two experiments, start a new sweep instead",
                            manifest.folder, manifest.origin.file, manifest.config_hash, now));
  return experiment;
}

}  // namespace

namespace {
RunStatus status_from_text(const std::string& text) {
  if (text == "completed") return RunStatus::Completed;
  if (text == "diverged") return RunStatus::Diverged;
  if (text == "failed") return RunStatus::Failed;
  if (text == "preempted") return RunStatus::Preempted;
  return RunStatus::Interrupted;  // interrupted, killed, running elsewhere
}

}  // namespace

RunResult result_from_folder(const PointState& state) {
  RunResult r;
  r.status = status_from_text(state.status);
  r.message = state.message;
  r.folder = state.folder;
  nlohmann::json j;
  try {
    j = read_run_summary(state.folder);
  } catch (const Error&) {
    return r;  // point_state() said why (its status is then "killed")
  }
  if (j.contains("final") && j["final"].is_object())
    for (const auto& [name, value] : j["final"].items())
      if (value.is_number()) r.final_metrics[name] = value.get<double>();
  if (j.contains("headline") && j["headline"].is_array())
    for (const auto& h : j["headline"])
      if (h.is_string()) r.headline.push_back(h.get<std::string>());
  if (j.contains("warnings") && j["warnings"].is_array())
    for (const auto& w : j["warnings"])
      if (w.is_string()) r.warnings.push_back(w.get<std::string>());
  return r;
}

namespace {

/// Runs (or submits) `todo` with the launcher the options and settings name; writes the
/// tables when the points have all ended. Returns the exit code.
int launch_points(Launcher& launcher, const SweepRun& s, const std::vector<SweepPoint>& points,
                  const std::vector<std::size_t>& todo, std::vector<RunResult>& results, const RunOptions& options,
                  const config::LauncherSettings& settings) {
  const SweepLaunch launch{s.manifest, s.registry, s.log, options, settings};
  if (!launcher.launch(launch, todo, results)) return 0;  // submitted; the points run on elsewhere
  const int code = finish_sweep(s, points, results, options);
  if (options.wait) {
    std::ifstream table(s.folder.file("sweep.md"));
    fmt::print("{}\n", std::string(std::istreambuf_iterator<char>(table), std::istreambuf_iterator<char>()));
  }
  return code;
}

}  // namespace

std::pair<std::string, int> run_sweep(const config::Experiment& experiment, const PluginRegistry& registry,
                                      const std::string& parent, const RunOptions& options,
                                      const SweepOrigin& origin) {
  const std::vector<SweepPoint> points = sweep_points(experiment);
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const std::string stem = fmt::format("{}-{}-sweep", timestamp_for_folder(), base::folder_name_part(experiment.name));
  if (options.dry_run) {  // the manifest in memory, for the folder the sweep would get
    const SweepManifest manifest = make_manifest(experiment, registry, points,
                                                 (fs::path(absolute_folder(parent)) / stem).string(), origin);
    RunLog nowhere;
    const SweepLaunch launch{manifest, registry, nowhere, options, experiment.launcher};
    fmt::print("{}", make_launcher(launcher_name(options, experiment.launcher))->describe(launch, all));
    return {manifest.folder, 0};
  }
  const std::unique_ptr<Launcher> launcher = make_launcher(launcher_name(options, experiment.launcher));
  launcher->prepare();  // before the folder: a launcher that cannot run leaves nothing behind
  const RunFolder folder(create_unique_folder(parent, stem));
  folder.write_file_atomic("config.yaml", config::to_yaml(run_config(experiment, registry)));
  const SweepManifest manifest = make_manifest(experiment, registry, points, folder.path(), origin);
  write_manifest(manifest);  // before any point runs
  RunLog log;
  log.open(folder.file("sweep.log"), false);
  const std::size_t jobs = static_cast<std::size_t>(std::max(1, options.jobs));
  log.info("sweep '{}': {} point(s), launcher {}{}", experiment.name, points.size(),
           launcher_name(options, experiment.launcher),
           launcher_name(options, experiment.launcher) == "local"
               ? fmt::format(", {} at a time", std::min(jobs, points.size()))
               : std::string());

  const SweepRun s{experiment, registry, manifest, folder, log};
  std::vector<RunResult> results(points.size());
  return {folder.path(), launch_points(*launcher, s, points, all, results, options, experiment.launcher)};
}

namespace {

/// Whether a point must run again on resume, and what to do with its folder first.
enum class Resume { Done, Elsewhere, Rerun, RunInPlace, Continue };

Resume resume_action(const PointState& state, bool slurm_jobs_queued, bool continues) {
  if (is_done(state.status)) return Resume::Done;
  if (state.status == "running") return Resume::Elsewhere;
  // A queued point whose jobs have all left the queue never started (cancelled, or its
  // array task failed before colearn ran): its folder is only the queued marker, or the
  // folder of an earlier attempt that continues from its checkpoint.
  if (state.status == "queued")
    return slurm_jobs_queued ? Resume::Elsewhere : continues ? Resume::Continue : Resume::RunInPlace;
  return continues ? Resume::Continue : Resume::Rerun;
}

}  // namespace

bool continues_from_checkpoint(const ManifestPoint& point, const PointState& state,
                               std::optional<CheckpointReader>* checkpoint) {
  const std::string& status = state.status;
  if (status != "killed" && status != "interrupted" && status != "preempted" && status != "queued") return false;
  if (state.folder.empty() || !resumable(state.folder)) return false;
  try {
    CheckpointReader read = read_run_checkpoint(state.folder);
    // Written for this very point: a checkpoint of another config is never continued.
    if (text_hash(read_run_records(read).config) != point.config_hash) return false;
    if (checkpoint) checkpoint->emplace(std::move(read));
    return true;
  } catch (const Error&) {
    return false;  // damaged: the point runs again, its folder (and checkpoint) kept aside
  }
}

RunResult run_point(const SweepManifest& manifest, std::size_t index, const PluginRegistry& registry, bool console,
                    const std::atomic<bool>& interrupted) {
  const ManifestPoint& point = manifest.points.at(index);
  const PointState state = point_state(manifest, point);
  std::optional<CheckpointReader> checkpoint;
  if (continues_from_checkpoint(point, state, &checkpoint))
    return run_in_folder(checkpoint_experiment(*checkpoint), registry, state.folder, console, interrupted, &*checkpoint);
  const config::Experiment experiment = manifest_point_experiment(manifest, index);
  if (state.status == "queued")  // made by a launcher at submission: run into it
    return run_in_folder(experiment, registry, state.folder, console, interrupted, nullptr);
  return run_one(experiment, registry, manifest.folder, point.name, console, interrupted);
}

namespace {
nlohmann::json read_summary(const std::string& folder) {
  try {
    return read_run_summary(folder);
  } catch (const Error&) {
    return nullptr;
  }
}
}  // namespace

int resume_sweep(const std::string& sweep_folder, const RunOptions& options,
                 const std::vector<std::string>& launcher_overrides) {
  SweepManifest manifest = read_manifest(sweep_folder);
  for (const std::string& o : launcher_overrides)
    if (o.rfind("launcher.", 0) != 0 && o.rfind("++launcher.", 0) != 0 && o.rfind("+launcher.", 0) != 0)
      throw Error(fmt::format("sweep resume: '{}': only launcher settings (launcher.KEY=VALUE) may change on resume", o));
  manifest.origin.overrides.insert(manifest.origin.overrides.end(), launcher_overrides.begin(), launcher_overrides.end());
  PluginRegistry registry;
  const config::Experiment experiment = recomposed(manifest, registry);
  const std::vector<SweepPoint> points = sweep_points(experiment);
  if (points.size() != manifest.points.size())
    throw Error(fmt::format("{}: the manifest has {} points, the experiment {}", manifest.folder,
                            manifest.points.size(), points.size()));
  const std::string launcher = launcher_name(options, experiment.launcher);
  const std::unique_ptr<Launcher> chosen = make_launcher(launcher);
  chosen->prepare();  // before any folder is moved aside
  RunLog log;
  log.open((fs::path(manifest.folder) / "sweep.log").string(), false);
  bool any_queued = false;
  for (const ManifestPoint& p : manifest.points) any_queued = any_queued || point_state(manifest, p).status == "queued";
  const bool queued = any_queued && !slurm_jobs_in_queue(manifest.folder).empty();
  std::vector<RunResult> results(points.size());
  std::vector<std::size_t> todo;
  for (const ManifestPoint& p : manifest.points) {
    const PointState state = point_state(manifest, p);
    switch (resume_action(state, queued, continues_from_checkpoint(p, state))) {
      case Resume::Done: results[p.index] = result_from_folder(state); break;
      case Resume::Elsewhere:
        results[p.index].status = RunStatus::Interrupted;
        results[p.index].message = fmt::format("still {} elsewhere; not resumed", state.status);
        log.warn("{}: {}", p.name, results[p.index].message);
        break;
      case Resume::RunInPlace:
        fs::remove_all(state.folder);  // the queued marker only: the launcher makes the folder again
        todo.push_back(p.index);
        break;
      case Resume::Rerun:
        set_aside(manifest, state);
        todo.push_back(p.index);
        break;
      case Resume::Continue:
        log.info("{}: {}, continues from its checkpoint", p.name, state.status);
        todo.push_back(p.index);
        break;
    }
  }
  log.info("sweep resumed: {} of {} point(s) to run, launcher {}", todo.size(), points.size(), launcher);
  if (!options.quiet)
    fmt::print(stderr, "colearn: resuming {}: {} of {} point(s) to run ({})\n", manifest.folder, todo.size(),
               points.size(), launcher);
  install_interrupt_handlers();
  const SweepRun s{experiment, registry, manifest, RunFolder(manifest.folder), log};
  const int code = launch_points(*chosen, s, points, todo, results, options, experiment.launcher);
  fmt::print("{}\n", manifest.folder);
  return code;
}

int run_manifest_point(const std::string& sweep_folder, std::size_t index, const RunOptions& options) {
  const SweepManifest manifest = read_manifest(sweep_folder);
  const config::Experiment experiment = manifest_point_experiment(manifest, index);
  const ManifestPoint& point = manifest.points[index];
  const PointState state = point_state(manifest, point);
  if (is_done(state.status)) {
    fmt::print(stderr, "colearn: point {} ({}) is already {}\n", index, point.name, state.status);
    fmt::print("{}\n", state.folder);
    return 0;
  }
  if (state.status == "running")
    throw Error(fmt::format("{}: point {} ({}) is running in another process", manifest.folder, index, point.name));
  // A preempted array task, requeued, continues its point from the checkpoint; an attempt
  // that cannot (failed, or no checkpoint) is kept aside and the point runs again.
  if (state.status != "queued" && !continues_from_checkpoint(point, state)) set_aside(manifest, state);
  PluginRegistry registry;
  scan_plugins(experiment, registry);
  validate_experiment(experiment, registry);
  install_interrupt_handlers();
  const RunResult result = run_point(manifest, index, registry, !options.quiet, interrupt_flag());
  if (result.status != RunStatus::Completed) fmt::print(stderr, "colearn: {}: {}\n", to_string(result.status), result.message);
  fmt::print("{}\n", result.folder);
  return exit_code(result);
}

std::string sweep_status(const std::string& sweep_folder) {
  const SweepManifest manifest = read_manifest(sweep_folder);
  std::map<std::string, std::size_t> counts;
  std::string table = "| # | point | status | note |\n|---|---|---|---|\n";
  for (const ManifestPoint& p : manifest.points) {
    const PointState state = point_state(manifest, p);
    ++counts[state.status];
    std::string note = state.message;
    if (state.status == "queued") note = slurm_queued_note(manifest.folder, read_summary(state.folder));
    std::replace(note.begin(), note.end(), '\n', ' ');
    std::replace(note.begin(), note.end(), '|', '/');
    table += fmt::format("| {} | {} | {} | {} |\n", p.index, p.name, state.status, note);
  }
  const std::vector<std::string> order{"completed", "running", "queued",   "killed",
                                       "failed",    "interrupted", "diverged", "pending"};
  std::vector<std::string> parts;
  for (const std::string& status : order)
    if (counts.count(status)) parts.push_back(fmt::format("{} {}", counts[status], status));
  for (const auto& entry : counts)
    if (std::find(order.begin(), order.end(), entry.first) == order.end())
      parts.push_back(fmt::format("{} {}", entry.second, entry.first));
  return fmt::format("sweep {} ({}): {} point(s): {}\n\n{}", manifest.name, manifest.folder, manifest.points.size(),
                     fmt::join(parts, ", "), table);
}

}  // namespace colearn::host::run
