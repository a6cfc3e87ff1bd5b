// One run: folder, config.yaml, run.log, the task, plots, summary.json.
#include "host/engine/runner.hpp"

#include <chrono>
#include <filesystem>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "colearn/version.hpp"
#include "host/config/node.hpp"
#include "host/config/resolve.hpp"
#include "host/tasks/control/control_config.hpp"
#include "host/tasks/control/control_task.hpp"
#include "host/run/console/interrupt.hpp"
#include "host/run/plugins/plugin_build.hpp"
#include "host/run/plots/metric_plots.hpp"
#include "host/run/files/provenance.hpp"
#include "host/run/files/run_state.hpp"
#include "host/run/files/summary.hpp"
#include "host/run/training/training_loop.hpp"
#include "host/engine/memory_check.hpp"
#include "host/engine/sweep.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

void scan_plugins(const config::Experiment& experiment, PluginRegistry& registry) {
  std::vector<std::string> directories = experiment.plugin_path;
  for (const std::string& d : PluginRegistry::default_search_path()) directories.push_back(d);
  registry.scan(directories);
}

HostContext host_context_for(const config::Experiment& experiment, const std::string& run_dir) {
  HostContext context;
  context.data_dir = experiment.data_dir;
  std::error_code ec;
  const fs::path file = fs::absolute(experiment.file, ec);
  context.config_dir = ec ? fs::path(experiment.file).parent_path().string() : file.parent_path().string();
  context.run_dir = run_dir;
  return context;
}

namespace {

/// What validation already built, by the text of the sections it was built from: sweep
/// points that differ elsewhere need no second learner or plant.
struct ValidatedSections {
  std::set<std::string> learners;
  std::set<std::string> plants;
};

std::string section_key(const config::PluginChoice& choice, const config::Node& extra) {
  return choice.plugin + "\n" + config::to_yaml(choice.params) + config::to_yaml(extra);
}

config::Node phases_node(const config::Experiment& experiment) {
  const config::Node* schedule = experiment.resolved.find("schedule");
  const config::Node* phases = schedule ? schedule->find("phases") : nullptr;
  return phases ? *phases : config::Node{};
}

void validate_one(const config::Experiment& experiment, const PluginRegistry& registry, ValidatedSections& built) {
  const HostContext context = host_context_for(experiment, "");
  // A control task collects its own data (robot_log); a dataset section is optional there.
  if (experiment.task != "control" || !experiment.dataset.plugin.empty())
    resolve_plugin(experiment.dataset, PluginKind::Dataset, registry, context);
  const ResolvedPlugin learner = resolve_plugin(experiment.learner, PluginKind::Learner, registry, context);
  // Constructing the learner loads nothing but runs its own multi-parameter checks.
  if (built.learners.insert(section_key(experiment.learner, phases_node(experiment))).second) {
    const auto made = create_plugin<Learner>(learner, experiment.learner, registry, context);
    check_schedule_phases(*made, experiment.schedule.phases);
    check_learner_memory(*made, shape_before_data(), experiment.learner, false);
  }
  if (experiment.task == "control") {
    if (!experiment.plant)
      throw config::LocatedError(experiment.resolved.where, "task: control needs a 'plant:' section");
    const ResolvedPlugin plant = resolve_plugin(*experiment.plant, PluginKind::Plant, registry, context);
    if (built.plants.insert(section_key(*experiment.plant, experiment.control)).second) {
      const auto made_plant = create_plugin<Plant>(plant, *experiment.plant, registry, context);
      control::parse_control(experiment.control, made_plant->info().joints);
    }
  }
}

}  // namespace

void validate_experiment(const config::Experiment& experiment, const PluginRegistry& registry) {
  ValidatedSections built;
  validate_one(experiment, registry, built);
  if (experiment.sweep.empty()) return;
  // One check per grid cell: seeds change no types.
  std::size_t last_cell = static_cast<std::size_t>(-1);
  for (const SweepPoint& point : sweep_points(experiment)) {
    if (point.cell == last_cell) continue;
    last_cell = point.cell;
    validate_one(point_experiment(experiment, point), registry, built);
  }
}

namespace {
/// A certificate that failed at some step is a warning: the run's numbers stand, but the
/// convergence condition (eqs. 39-40) did not hold for them.
void warn_violated_certificates(RunContext& ctx) {
  for (const auto& [name, c] : ctx.summary.convergence) {
    if (c.violating_steps == 0) continue;
    const std::string warning = fmt::format(
        "convergence certificate {} violated at {} of {} steps (smallest value {:.6g}): the convergence condition "
        "(eqs. 39-40) did not hold",
        name, c.violating_steps, c.steps_checked, c.min_value);
    ctx.log.warn("{}", warning);
    ctx.summary.warnings.push_back(warning);
  }
}
}  // namespace

namespace {
/// summary.json while the run runs: what is known at the start, status "running", the
/// process (pid, host) and, added by the Heartbeat, the time of the last heartbeat.
nlohmann::json running_summary(const RunContext& ctx, const RunTimes& times) {
  nlohmann::json j = summary_json(ctx, times);
  j["status"] = "running";
  j["message"] = "";
  j["process"] = this_process();
  j["heartbeat_seconds"] = kHeartbeatSeconds;
  return j;
}
}  // namespace

int exit_code(const RunResult& result) {
  switch (result.status) {
    case RunStatus::Completed: return 0;
    case RunStatus::Interrupted: return kInterruptedExitCode;
    case RunStatus::Failed: return result.config_error ? 2 : 1;
    case RunStatus::Diverged: return 1;
  }
  return 1;
}

RunResult run_one(const config::Experiment& experiment, const PluginRegistry& registry, const std::string& parent,
                  const std::string& stem, bool console, const std::atomic<bool>& interrupted) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  RunResult result;
  result.folder = create_unique_folder(parent, stem);
  RunContext ctx(experiment, registry, host_context_for(experiment, result.folder), RunFolder(result.folder),
                 interrupted, console);
  RunTimes times;
  times.started = timestamp_iso8601();
  ctx.summary.provenance = build_provenance();
  ctx.summary.provenance["experiment_repository"] = experiment_repository(experiment.file);
  std::optional<Heartbeat> heartbeat;  // summary.json says "running" until the final one replaces it
  try {
    ctx.log.open(ctx.folder.file("run.log"), console);
    ctx.log.info("colearn {}: experiment '{}' ({}), task {}, seed {}", framework_version(), experiment.name,
                 experiment.file, experiment.task, experiment.seed);
    ctx.log.info("run folder {}", result.folder);
    ctx.folder.write_file_atomic("config.yaml", config::to_yaml(config::with_plugin_defaults(experiment, registry)));
    heartbeat.emplace(ctx.folder.file("summary.json"), running_summary(ctx, times));
    if (experiment.task == "supervised") {
      run_supervised_task(ctx);
    } else if (experiment.task == "control") {
      control::run_control_task(ctx);
    } else {
      throw Error(fmt::format("unknown task '{}'; expected supervised or control", experiment.task));
    }
  } catch (const std::exception& error) {
    ctx.progress.finish();
    const bool ours = dynamic_cast<const Error*>(&error) != nullptr;
    result.config_error = is_config_error(error);
    ctx.summary.stop(RunStatus::Failed, ours ? error.what() : fmt::format("internal error: {}", error.what()));
    ctx.log.warn("run failed: {}", ctx.summary.message);
  }

  warn_violated_certificates(ctx);
  if (experiment.output.plots) {
    try {
      for (const std::string& problem : plot_metrics(ctx.folder)) {
        ctx.log.warn("plots: {}", problem);
        ctx.summary.warnings.push_back("plots: " + problem);
      }
    } catch (const std::exception& error) {
      ctx.log.warn("plots: {}", error.what());
      ctx.summary.warnings.push_back(std::string("plots: ") + error.what());
    }
  }

  heartbeat.reset();  // stopped before the final summary, so nothing overwrites it
  times.finished = timestamp_iso8601();
  times.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  try {
    nlohmann::json summary = summary_json(ctx, times);
    summary["process"] = this_process();
    ctx.folder.write_file_atomic("summary.json", summary.dump(2) + "\n");
  } catch (const std::exception& error) {
    ctx.summary.stop(RunStatus::Failed, error.what());
    ctx.log.warn("{}", error.what());
  }
  ctx.log.info("finished: {}{}{} ({:.1f} s)", to_string(ctx.summary.status), ctx.summary.message.empty() ? "" : ": ",
               ctx.summary.message, times.total_seconds);
  result.status = ctx.summary.status;
  result.message = ctx.summary.message;
  result.final_metrics = ctx.summary.final_metrics;
  result.headline = ctx.summary.headline;
  result.warnings = ctx.summary.warnings;
  result.seconds = times.total_seconds;
  return result;
}

namespace {
std::string finals_line(const std::map<std::string, double>& finals) {
  std::string line;
  for (const auto& [name, value] : finals)
    if (name.rfind("test_", 0) == 0) line += fmt::format(" {}={:.6g}", name, value);
  return line;
}
}  // namespace

int run_experiment_file(const std::string& file, const std::vector<std::string>& overrides, const RunOptions& options) {
  config::ComposeOptions compose_options;
  compose_options.multirun = options.multirun;
  compose_options.first_override_index = 1;
  const config::Node root = config::compose(file, overrides, compose_options);
  const config::Experiment experiment = config::parse_experiment(root, file);
  PluginRegistry registry;
  scan_plugins(experiment, registry);
  if (options.print_config) {
    fmt::print("{}", config::to_yaml(config::with_plugin_defaults(experiment, registry)));
    return 0;
  }
  validate_experiment(experiment, registry);  // configuration errors: before any folder exists

  const std::string parent = options.out_dir.empty() ? experiment.output.dir : options.out_dir;
  install_interrupt_handlers();
  if (!experiment.sweep.empty()) {
    SweepOrigin origin;
    origin.file = absolute_folder(file);
    origin.overrides = overrides;
    origin.multirun = options.multirun;
    const auto [folder, code] = run_sweep(experiment, registry, parent, options, origin);
    fmt::print("{}\n", folder);
    return code;
  }
  const std::string stem = timestamp_for_folder() + "-" + safe_file_name(experiment.name);
  const RunResult result = run_one(experiment, registry, parent, stem, !options.quiet, interrupt_flag());
  if (options.quiet)  // the log's warnings were not echoed
    for (const std::string& warning : result.warnings) fmt::print(stderr, "colearn: warning: {}\n", warning);
  if (result.status == RunStatus::Interrupted) fmt::print(stderr, "colearn: {}\n", result.message);
  else if (result.status != RunStatus::Completed) fmt::print(stderr, "colearn: error: {}\n", result.message);
  if (!options.quiet) fmt::print("{}:{}\n", to_string(result.status), finals_line(result.final_metrics));
  fmt::print("{}\n", result.folder);
  std::fflush(stdout);
  return exit_code(result);
}

}  // namespace colearn::host::run
