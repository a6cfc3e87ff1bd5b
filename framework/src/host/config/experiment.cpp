// parse_experiment (experiment.hpp): the composed tree read into a typed Experiment, every
// host section through the binder (bind.hpp).
#include "host/config/experiment.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include <fmt/format.h>

#include "host/base/folder_names.hpp"
#include "host/config/bind.hpp"
#include "host/config/host_sections.hpp"
#include "host/config/keys.hpp"
#include "host/config/limits.hpp"
#include "host/config/suggest.hpp"
#include "host/paths.hpp"

namespace colearn::host::config {

namespace fs = std::filesystem;

namespace {

// The deepest existing map along `dotted` and its keys, for a "did you mean" on sweep keys.
std::vector<std::string> sibling_keys(const Node& root, const std::string& dotted, std::string* prefix) {
  const std::vector<std::string> parts = split_dotted(dotted);
  const Node* node = &root;
  std::string walked;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const Node* child = node->find(parts[i]);
    if (!child || !child->is_map()) break;
    node = child;
    walked = join_key(walked, parts[i]);
  }
  std::vector<std::string> keys;
  for (const auto& entry : node->entries) keys.push_back(join_key(walked, entry.first));
  *prefix = walked;
  return keys;
}

// Refuses a sweep of more than limits::kMaxSweepPoints points before anything is built
// for its points (the product is checked as it grows, so it cannot overflow).
void check_sweep_size(const Sweep& sweep) {
  std::size_t points = std::max<std::size_t>(1, sweep.seeds.size());
  bool too_many = points > limits::kMaxSweepPoints;
  std::vector<std::string> shape;
  for (const auto& axis : sweep.grid) {
    shape.push_back(fmt::format("{} ({})", axis.second.size(), limits::excerpt(axis.first)));
    too_many = too_many || axis.second.size() > limits::kMaxSweepPoints / points;
    if (!too_many) points *= axis.second.size();
  }
  if (!sweep.seeds.empty()) shape.push_back(fmt::format("{} seeds", sweep.seeds.size()));
  if (too_many) {
    std::string product;
    for (const auto& part : shape) product += (product.empty() ? "" : " x ") + part;
    throw LocatedError(sweep.where, fmt::format("sweep: {} makes more than {} points, the most one sweep may have "
                                                "(docs/limits.md)",
                                                product, limits::kMaxSweepPoints));
  }
}

Sweep read_sweep(const Node& node, const Node& root) {
  Sweep sweep;
  sweep.where = node.where;
  const BoundSection keys(&node, sweep_schema(), "sweep");
  if (const Node* grid = keys.get("grid"); grid && !grid->is_map() && !grid->is_null())
    throw LocatedError(grid->where, "sweep.grid: expected a map of dotted config keys to lists of values, got " +
                                        grid->describe());
  if (const Node* grid = keys.get("grid"); grid && grid->is_map()) {
    if (grid->entries.size() > limits::kMaxSweepAxes)
      throw LocatedError(grid->where, fmt::format("sweep.grid: {} keys; at most {} are accepted (docs/limits.md)",
                                                  grid->entries.size(), limits::kMaxSweepAxes));
    for (std::size_t i = 0; i < grid->entries.size(); ++i) {
      const auto& [key, values] = grid->entries[i];
      const SourceLocation& key_at = i < grid->key_where.size() ? grid->key_where[i] : grid->where;
      check_key_parts(key, key_at, "sweep.grid key");
      if (!is_valid_dotted_key(key))
        throw LocatedError(key_at, fmt::format("sweep.grid: expected a dotted config key, got '{}'",
                                               limits::excerpt(key)));
      if (key == "sweep" || key.rfind("sweep.", 0) == 0)
        throw LocatedError(key_at, "sweep.grid: a sweep cannot vary its own settings");
      if (key == "launcher" || key.rfind("launcher.", 0) == 0)
        throw LocatedError(key_at, "sweep.grid: a sweep cannot vary its launcher (the launcher runs all its points)");
      if (!root.find_path(key)) {
        std::string prefix;
        std::vector<std::string> nearby = sibling_keys(root, key, &prefix);
        nearby.erase(std::remove(nearby.begin(), nearby.end(), "sweep"), nearby.end());
        const std::string hint =
            key == "seed" ? "; use sweep.seeds to repeat over seeds" : did_you_mean(key, nearby);
        throw LocatedError(key_at,
                           fmt::format("sweep.grid: '{}' is not a key of the composed config{} (only keys written "
                                       "in the config can be swept: write it with its default value first)",
                                       limits::excerpt(key), hint));
      }
      if (!values.is_sequence() || values.items.empty())
        throw LocatedError(values.where, fmt::format("sweep.grid.{}: expected a non-empty list of values, got {}",
                                                     limits::excerpt(key), values.describe()));
      sweep.grid.emplace_back(key, values.items);
    }
  }
  if (const Node* labels = keys.get("labels"); labels && !labels->is_null()) {
    if (!labels->is_map())
      throw LocatedError(labels->where, "sweep.labels: expected a map of grid keys to lists of names, got " +
                                            labels->describe());
    for (std::size_t i = 0; i < labels->entries.size(); ++i) {
      const std::string& key = labels->entries[i].first;
      const Node& names = labels->entries[i].second;
      const SourceLocation& key_at = i < labels->key_where.size() ? labels->key_where[i] : labels->where;
      const auto axis = std::find_if(sweep.grid.begin(), sweep.grid.end(), [&](const auto& a) { return a.first == key; });
      if (axis == sweep.grid.end())
        throw LocatedError(key_at, fmt::format("sweep.labels: '{}' is not a key of sweep.grid", key));
      if (!names.is_sequence() || names.items.size() != axis->second.size())
        throw LocatedError(names.where, fmt::format("sweep.labels.{}: expected a list of {} names, one per value of "
                                                    "sweep.grid.{}, got {}",
                                                    key, axis->second.size(), key, names.describe()));
      std::vector<std::string>& out = sweep.labels[key];
      for (std::size_t k = 0; k < names.items.size(); ++k) {
        out.push_back(read_string(names.items[k], fmt::format("sweep.labels.{}[{}]", key, k)));
        if (out.back().empty())
          throw LocatedError(names.items[k].where, fmt::format("sweep.labels.{}[{}]: expected a name, got ''", key, k));
      }
    }
  }
  if (keys.given("seeds")) {
    const std::vector<std::int64_t>& seeds = keys.params().get_int_list("seeds");
    if (seeds.empty())
      throw LocatedError(keys.get("seeds")->where, "sweep.seeds: expected a non-empty list of integers in [0, inf), got []");
    for (const std::int64_t seed : seeds) sweep.seeds.push_back(static_cast<std::uint64_t>(seed));
  }
  check_sweep_size(sweep);
  return sweep;
}

Schedule read_schedule(const Node* node, bool phases_required, const std::string& task,
                       const SourceLocation& fallback) {
  Schedule schedule;
  const BoundSection keys(node, schedule_schema(), "schedule");
  schedule.shuffle = keys.params().get_bool("shuffle");
  schedule.limit_train = static_cast<std::size_t>(keys.params().get_int("limit_train"));
  schedule.limit_test = static_cast<std::size_t>(keys.params().get_int("limit_test"));
  const Node* phases = keys.get("phases");
  if (!phases) {
    if (!phases_required) return schedule;
    if (!keys.present())
      throw LocatedError(fallback, "missing required key 'schedule' (with 'phases': the training phases and their "
                                   "epochs, needed for task: " + task + ")");
    keys.missing("phases", "a list of {phase: NAME, epochs: N}, needed for task: " + task, fallback);
  }
  if (!phases->is_sequence() || phases->items.empty())
    throw LocatedError(phases->where, "schedule.phases: expected a non-empty list of {phase: NAME, epochs: N}, got " +
                                          phases->describe());
  for (std::size_t i = 0; i < phases->items.size(); ++i) {
    const Node& item = phases->items[i];
    const std::string path = fmt::format("schedule.phases[{}]", i);
    if (!item.is_map())
      throw LocatedError(item.where, fmt::format("{}: expected a map {{phase: NAME, epochs: N}}, got {}", path,
                                                 item.describe()));
    const BoundSection phase_keys(&item, phase_schema(), path);
    Phase phase;
    phase.where = item.where;
    if (!phase_keys.given("phase")) phase_keys.missing("phase", "the learner's phase name, e.g. pretrain", item.where);
    phase.phase = phase_keys.params().get_string("phase");
    phase.epochs = static_cast<int>(phase_keys.params().get_int("epochs"));
    schedule.phases.push_back(std::move(phase));
  }
  return schedule;
}


/// A run's name becomes its folder's name: it may hold only what a folder name keeps as it
/// is (base/folder_names.hpp), so that it is never silently changed on the way.
void check_run_name(const std::string& name, const SourceLocation& where, bool given) {
  std::vector<std::string> bad;
  std::string suggestion;
  const auto note = [&bad](const std::string& what) {
    if (std::find(bad.begin(), bad.end(), what) == bad.end()) bad.push_back(what);
  };
  for (unsigned char c : name) {
    const bool keep = c < 0x80 && base::is_folder_name_character(static_cast<char>(c));
    if (!keep) note(c >= 0x80 ? std::string("non-ASCII") : fmt::format("'{}'", limits::excerpt(std::string(1, c))));
    if (keep) suggestion += static_cast<char>(c);
    else if (c < 0x80 || (c & 0xC0) == 0xC0) suggestion += '_';  // one '_' per character, not per byte
  }
  if (name.front() == '.') note("a leading '.'");
  if (bad.empty()) return;
  if (suggestion.empty() || suggestion.front() == '.') suggestion = "run" + suggestion;
  throw LocatedError(where, fmt::format("name: '{}' {} characters a folder name cannot hold as they are ({}); a run "
                                        "is named after it, so use letters, digits and ._+=-,~ (e.g. '{}'){}",
                                        limits::excerpt(name), given ? "has" : "(the file's name) has",
                                        join_names(bad),
                                        suggestion, given ? "; description: holds free text" : ", or give name:"));
}

/// A folder the file names must exist: a typo there would otherwise show up later, far away
/// (a dataset's missing file, a plugin "not found").
void require_folder(const std::string& folder, const Node& at, const std::string& key, const std::string& what) {
  std::error_code ec;
  if (fs::is_directory(folder, ec)) return;
  const bool exists = fs::exists(folder, ec);
  throw LocatedError(at.where, fmt::format("{}: expected {}, got '{}': {}", key, what, limits::excerpt(at.scalar),
                                           exists ? "not a folder" : "no such folder (" + folder + ")"));
}

const TaskSchema& find_schema(const std::vector<TaskSchema>& tasks, const std::string& name, const Node& at) {
  std::vector<std::string> names;
  for (const TaskSchema& t : tasks) {
    if (t.name == name) return t;
    names.push_back(t.name);
  }
  std::string expected;
  for (std::size_t i = 0; i < names.size(); ++i)
    expected += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  throw LocatedError(at.where, fmt::format("task: expected {}, got '{}'{}", expected, name, did_you_mean(name, names)));
}

// The owner of a task section that this experiment's task does not have, for the message.
std::string section_owner(const std::vector<TaskSchema>& tasks, const std::string& key) {
  for (const TaskSchema& t : tasks) {
    for (const auto& section : t.plugin_sections)
      if (section.first == key) return t.name;
    for (const auto& section : t.settings_sections)
      if (section == key) return t.name;
  }
  return "";
}

// The task's own sections: each plugin section required, settings sections maps.
void read_task_sections(const BoundSection& top, const Node& root, const TaskSchema& task, const SourceLocation& file_start,
                        Experiment& exp) {
  for (const auto& [section, kind] : task.plugin_sections) {
    if (const Node* v = top.get(section)) exp.task_plugins[section] = read_plugin_choice(*v, section, kind);
    else top.missing(section, fmt::format("the {} plugin, needed for task: {}", to_string(kind), task.name), file_start);
  }
  for (const std::string& section : task.settings_sections) {
    Node settings;
    settings.where = root.where;
    if (const Node* v = top.get(section)) {
      if (!v->is_map() && !v->is_null())
        throw LocatedError(v->where, fmt::format("{}: expected a map of task: {} settings, got {}", section, task.name,
                                                 v->describe()));
      settings = *v;
    }
    exp.task_settings[section] = std::move(settings);
  }
}

}  // namespace

const PluginChoice& Experiment::plugin_section(const std::string& section) const {
  const auto it = task_plugins.find(section);
  if (it == task_plugins.end())
    throw Error(fmt::format("host bug: task '{}' declares no plugin section '{}'", task, section));
  return it->second;
}

const Node& Experiment::settings(const std::string& section) const {
  const auto it = task_settings.find(section);
  if (it == task_settings.end())
    throw Error(fmt::format("host bug: task '{}' declares no settings section '{}'", task, section));
  return it->second;
}

namespace {

/// The host's path keys (data_dir, plugin_path, init_from), which arrive absolute (declared
/// as paths: the binder applies the path rule); a folder the user names must exist.
void read_host_paths(const BoundSection& top, Experiment& exp) {
  const Params& keys = top.params();
  if (top.given("data_dir")) {
    exp.data_dir = keys.get_string("data_dir");
    // The default folder need not exist yet (scripts/fetch-data.sh makes it, and a dataset
    // that needs it says so); config.yaml and a sweep's manifest write it out as given.
    if (fs::path(exp.data_dir).lexically_normal() != fs::path(default_data_dir()).lexically_normal())
      require_folder(exp.data_dir, *top.get("data_dir"), "data_dir", "the folder datasets read their files from");
  } else {
    exp.data_dir = default_data_dir();
  }
  if (top.given("plugin_path")) {
    const Node& list = *top.get("plugin_path");
    exp.plugin_path = keys.get_string_list("plugin_path");
    for (std::size_t i = 0; i < exp.plugin_path.size(); ++i)
      require_folder(exp.plugin_path[i], list.items[i], fmt::format("plugin_path[{}]", i), "a folder of plugin libraries");
  }
  if (top.given("init_from") && !keys.get_string("init_from").empty()) {
    exp.init_from_where = top.get("init_from")->where;
    exp.init_from = keys.get_string("init_from");
  }
}

}  // namespace

Experiment parse_experiment(const Node& root, const std::string& file, const std::vector<TaskSchema>& tasks) {
  if (!root.is_map())
    throw LocatedError(root.where, "expected a map of experiment keys at the top, got " + root.describe());
  Experiment exp;
  exp.file = file;
  exp.resolved = root;
  HostSection declared = top_schema();
  for (const TaskSchema& t : tasks) {
    for (const auto& section : t.plugin_sections)
      declared.structured.push_back({section.first, kPluginSectionShape, "task: " + t.name, section.second});
    for (const auto& section : t.settings_sections)
      declared.structured.push_back({section, "section " + section, "task: " + t.name, std::nullopt, "", section});
  }
  const BoundSection top(&root, declared, "");
  const Params& keys = top.params();
  const SourceLocation file_start = root.where.file.empty() ? SourceLocation{file, 1, 1} : root.where;

  exp.name = top.given("name") ? top.non_empty("name", "a non-empty name") : fs::path(file).stem().string();
  check_run_name(exp.name, top.given("name") ? top.get("name")->where : file_start, top.given("name"));
  exp.description = keys.get_string("description");
  exp.seed = static_cast<std::uint64_t>(keys.get_int("seed"));
  exp.task = keys.get_string("task");
  const TaskSchema& task = find_schema(tasks, exp.task, top.given("task") ? *top.get("task") : root);

  read_host_paths(top, exp);

  if (const Node* v = top.get("dataset")) exp.dataset = read_plugin_choice(*v, "dataset", PluginKind::Dataset);
  else if (task.needs_dataset) top.missing("dataset", "the dataset plugin, needed for task: " + task.name, file_start);
  else {
    exp.dataset.section = "dataset";
    exp.dataset.kind = PluginKind::Dataset;
  }

  if (const Node* v = top.get("learner")) exp.learner = read_plugin_choice(*v, "learner", PluginKind::Learner);
  else top.missing("learner", "the learner plugin", file_start);

  // A section of another task is an error here, not silently ignored.
  for (std::size_t i = 0; i < root.entries.size(); ++i) {
    const std::string& key = root.entries[i].first;
    const std::string owner = section_owner(tasks, key);
    if (owner.empty() || owner == task.name) continue;
    throw LocatedError(i < root.key_where.size() ? root.key_where[i] : root.where,
                       fmt::format("{}: only used with task: {} (this experiment is task: {})", key, owner, task.name));
  }
  read_task_sections(top, root, task, file_start, exp);

  exp.schedule = read_schedule(top.get("schedule"), task.needs_phases, task.name, file_start);

  {
    const BoundSection evaluation(top.get("evaluation"), evaluation_schema(), "evaluation");
    exp.evaluation.train_metrics = evaluation.params().get_bool("train_metrics");
    exp.evaluation.every_epochs = static_cast<int>(evaluation.params().get_int("every_epochs"));
  }
  {
    const BoundSection output(top.get("output"), output_schema(), "output");
    exp.output.dir = output.non_empty("dir", "a folder name");
    exp.output.plots = output.params().get_bool("plots");
    exp.output.checkpoint = output.params().get_bool("checkpoint");
    exp.output.checkpoint_seconds = output.params().get_real("checkpoint_seconds");
  }
  if (const Node* v = top.get("sweep"); v && !v->is_null()) exp.sweep = read_sweep(*v, root);
  exp.launcher = read_launcher_settings(top.get("launcher"), file_start);
  exp.figures = read_figures(top.get("figures"), exp.sweep);
  return exp;
}

}  // namespace colearn::host::config
