// One run: folder, config.yaml, run.log, the task, plots, summary.json.
#include "host/engine/runner.hpp"

#include <chrono>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "colearn/version.hpp"
#include "host/base/folder_names.hpp"
#include "host/config/compose.hpp"
#include "host/config/node.hpp"
#include "host/config/yaml_text.hpp"
#include "host/config/resolve.hpp"
#include "host/run/console/interrupt.hpp"
#include "host/run/building/plugin_build.hpp"
#include "host/report/report.hpp"
#include "host/run/plots/metric_plots.hpp"
#include "host/run/plots/study_figures.hpp"
#include "host/run/files/provenance.hpp"
#include "host/run/files/run_state.hpp"
#include "host/run/files/summary.hpp"
#include "host/engine/launchers/launcher.hpp"
#include "host/engine/launchers/slurm.hpp"
#include "host/engine/sweep.hpp"
#include "host/tasks/registry.hpp"
#include "host/engine/sweep_manifest.hpp"
#include "host/run/state/run_checkpoint.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

config::Node run_config(const config::Experiment& experiment, const PluginRegistry& registry) {
  return config::resolved_config(experiment, registry, tasks::find(experiment.task).settings());
}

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

void validate_experiment(const config::Experiment& experiment, const PluginRegistry& registry) {
  tasks::ValidationContext context(registry, host_context_for(experiment, ""));
  if (experiment.sweep.empty()) {
    tasks::find(experiment.task).validate(experiment, context);
    return;
  }
  // One check per grid cell (seeds change no types); an error names the cell it is in, since
  // the same line of the file can be right in one cell and wrong in another.
  std::size_t last_cell = static_cast<std::size_t>(-1);
  for (const SweepPoint& point : sweep_points(experiment)) {
    if (point.cell == last_cell) continue;
    last_cell = point.cell;
    const config::Experiment at_point = point_experiment(experiment, point);
    try {
      tasks::find(at_point.task).validate(at_point, context);
    } catch (const config::LocatedError& e) {
      throw config::LocatedError(e.where(), fmt::format("in the sweep's cell {}: {}", point.cell_label, e.message()));
    } catch (const Error& e) {
      throw Error(fmt::format("in the sweep's cell {}: {}", point.cell_label, e.what()));
    }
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
  if (nlohmann::json slurm = slurm_job_record(); !slurm.is_null()) j["slurm"] = std::move(slurm);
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
    case RunStatus::Preempted: return kPreemptedExitCode;
  }
  return 1;
}

RunResult run_one(const config::Experiment& experiment, const PluginRegistry& registry, const std::string& parent,
                  const std::string& stem, bool console, const std::atomic<bool>& interrupted) {
  return run_in_folder(experiment, registry, create_unique_folder(parent, stem), console, interrupted, nullptr);
}

namespace {

/// overrides.yaml: the overrides as typed, one list item each (Hydra's habit); [] for none.
std::string overrides_yaml(const std::vector<std::string>& overrides) {
  config::Node list;
  list.kind = config::Node::Kind::Sequence;
  for (const std::string& o : overrides) {
    config::Node item;
    item.kind = config::Node::Kind::Scalar;
    item.scalar = o;
    item.quoted = true;
    list.items.push_back(std::move(item));
  }
  return overrides.empty() ? "[]\n" : config::to_yaml(list);
}

void drop_repeats(std::vector<std::string>& items) {
  std::set<std::string> seen;
  std::vector<std::string> kept;
  for (std::string& item : items)
    if (seen.insert(item).second) kept.push_back(std::move(item));
  items = std::move(kept);
}

}  // namespace

config::Experiment checkpoint_experiment(const CheckpointReader& checkpoint) {
  const RunRecords records = read_run_records(checkpoint);
  const config::Node root = config::load_yaml_string(records.config, checkpoint.source() + " (run.config)");
  config::Experiment experiment = tasks::parse_experiment(root, records.experiment_file);
  experiment.resolved = root;
  return experiment;
}

namespace {

/// The log opened and the run's own files written before its task starts: config.yaml and
/// overrides.yaml for a new run (a resumed one keeps those it started with).
void open_run(RunContext& ctx, const config::Experiment& experiment, const PluginRegistry& registry,
              const std::string& folder, const CheckpointReader* resume, const RunRecords& records, bool console) {
  ctx.log.open(ctx.folder.file("run.log"), console);
  if (resume) {
    ctx.log.info("resuming from {} (resume {})", resume->source(), records.resumes);
    // The earlier process is gone: what it was writing when killed is debris.
    for (const std::string& name : remove_stale_temporaries(folder))
      ctx.log.info("removed {}, left by the earlier process killed while writing it", name);
  }
  ctx.log.info("colearn {}: experiment '{}' ({}), task {}, seed {}", framework_version(), experiment.name,
               experiment.file, experiment.task, experiment.seed);
  ctx.log.info("run folder {}", folder);
  if (!resume) {
    ctx.folder.write_file_atomic("config.yaml", config::to_yaml(run_config(experiment, registry)));
    ctx.folder.write_file_atomic("overrides.yaml", overrides_yaml(experiment.overrides));
  }
}

/// The outcome as the summary says it: an interrupt from SIGUSR1 is a preemption, violated
/// certificates are warnings, and what a resumed run recorded twice is said once.
void settle_outcome(RunContext& ctx, bool resumed) {
  if (ctx.summary.status == RunStatus::Interrupted && preempt_requested()) {
    ctx.summary.status = RunStatus::Preempted;
    ctx.summary.message = "preempted (SIGUSR1), checkpoint written: " + ctx.summary.message;
  }
  warn_violated_certificates(ctx);
  if (resumed) {
    drop_repeats(ctx.summary.headline);
    drop_repeats(ctx.summary.warnings);
  }
}

/// The run folder's plots (output.plots) and the experiment's `figures:` (a single run is a
/// study of one run; a figure of each run only with output.plots, as the other plots); a
/// plot that fails is a warning, never the run's failure.
void draw_plots(RunContext& ctx) {
  try {
    std::vector<std::string> problems;
    if (ctx.experiment.output.plots) problems = plot_metrics(ctx.folder);
    std::vector<config::FigureSpec> figures;
    for (const config::FigureSpec& f : ctx.experiment.figures)
      if (!f.per_run() || ctx.experiment.output.plots) figures.push_back(f);
    if (!figures.empty()) {
      StudyRun run;
      run.folder = ctx.folder.path();
      run.completed = ctx.summary.status == RunStatus::Completed;
      run.finals = ctx.summary.final_metrics;
      for (std::string& problem : draw_study_figures(figures, {run}, ctx.folder.path()))
        problems.push_back(std::move(problem));
    }
    for (const std::string& problem : problems) {
      ctx.log.warn("plots: {}", problem);
      ctx.summary.warnings.push_back("plots: " + problem);
    }
  } catch (const std::exception& error) {
    ctx.log.warn("plots: {}", error.what());
    ctx.summary.warnings.push_back(std::string("plots: ") + error.what());
  }
}

/// summary.json as the run ends (the heartbeat stopped before); a summary that cannot be
/// written fails the run, said in its log.
nlohmann::json write_final_summary(RunContext& ctx, const RunTimes& times, const RunRecords& records) {
  nlohmann::json summary;
  try {
    summary = summary_json(ctx, times);
    summary["process"] = this_process();
    if (records.resumes > 0) summary["resumes"] = records.resumes;
    if (nlohmann::json slurm = slurm_job_record(); !slurm.is_null()) summary["slurm"] = std::move(slurm);
    write_summary(ctx.folder.file("summary.json"), summary);
  } catch (const std::exception& error) {
    ctx.summary.stop(RunStatus::Failed, error.what());
    ctx.log.warn("{}", error.what());
  }
  return summary;
}

/// What the caller learns of the run: what the folder says (summary.json's final, with
/// convergence_held), so that a sweep's tables are the same whether its points ran in this
/// process or elsewhere (result_from_folder).
RunResult result_of(const RunContext& ctx, const nlohmann::json& summary, const RunTimes& times, RunResult result) {
  result.status = ctx.summary.status;
  result.message = ctx.summary.message;
  result.final_metrics = ctx.summary.final_metrics;
  if (summary.contains("final") && summary["final"].is_object())
    for (const auto& [name, value] : summary["final"].items())
      if (value.is_number()) result.final_metrics[name] = value.get<double>();
  result.headline = ctx.summary.headline;
  result.warnings = ctx.summary.warnings;
  result.seconds = times.total_seconds;
  return result;
}

}  // namespace

RunResult run_in_folder(const config::Experiment& experiment, const PluginRegistry& registry,
                        const std::string& folder, bool console, const std::atomic<bool>& interrupted,
                        const CheckpointReader* resume) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  RunResult result;
  result.folder = absolute_folder(folder);
  RunContext ctx(experiment, registry, host_context_for(experiment, result.folder), RunFolder(result.folder),
                 interrupted, console);
  RunTimes times;
  times.started = timestamp_iso8601();
  RunRecords records;
  if (resume) {
    records = read_run_records(*resume);
    times.started = records.started;
    ++records.resumes;
    ctx.resume = resume;
    load_summary_state(*resume, ctx.summary);
  }
  if (experiment.output.checkpoint)
    ctx.checkpoints = RunCheckpoints(ctx.folder.file(kCheckpointFileName), experiment.output.checkpoint_seconds);
  const auto seconds_so_far = [&] {
    return records.seconds_before + std::chrono::duration<double>(Clock::now() - start).count();
  };
  ctx.summary.provenance = build_provenance();
  ctx.summary.provenance["experiment_repository"] = experiment_repository(experiment.file);
  ctx.summary.provenance["invocation"] = invocation();
  std::optional<Heartbeat> heartbeat;  // summary.json says "running" until the final one replaces it
  try {
    open_run(ctx, experiment, registry, result.folder, resume, records, console);
    records.config = manifest_config_text(experiment, registry);
    ctx.config_text = records.config;
    records.experiment_file = absolute_folder(experiment.file);
    const auto run_part = ctx.checkpoints.add([&](CheckpointWriter& out) {
      out.put_string("run.task", experiment.task);
      out.put_string("run.config", records.config);
      out.put_string("run.experiment_file", records.experiment_file);
      out.put_string("run.started", times.started);
      out.put_real("run.seconds", seconds_so_far());
      out.put_int("run.resumes", records.resumes);
      save_summary_state(out, ctx.summary);
    });
    heartbeat.emplace(ctx.folder.file("summary.json"), running_summary(ctx, times));
    tasks::find(experiment.task).run(ctx);
  } catch (const std::exception& error) {
    ctx.progress.finish();
    const bool ours = dynamic_cast<const Error*>(&error) != nullptr;
    result.config_error = is_config_error(error);
    ctx.summary.stop(RunStatus::Failed, ours ? error.what() : fmt::format("internal error: {}", error.what()));
    ctx.log.warn("run failed: {}", ctx.summary.message);
  }
  settle_outcome(ctx, resume != nullptr);
  draw_plots(ctx);

  heartbeat.reset();  // stopped before the final summary, so nothing overwrites it
  times.finished = timestamp_iso8601();
  times.total_seconds = seconds_so_far();
  // A finished run needs no resume state (its model, if any, is in model.ckpt).
  if (ctx.summary.status == RunStatus::Completed || ctx.summary.status == RunStatus::Diverged) {
    std::error_code ignored;
    fs::remove(ctx.folder.file(kCheckpointFileName), ignored);
  }
  const nlohmann::json summary = write_final_summary(ctx, times, records);
  try {  // the results page, made from the folder as the report reads it: after summary.json
    report::write_html_report({}, ctx.folder.path());
  } catch (const std::exception& error) {
    ctx.log.warn("report.html: {}", error.what());
  }
  ctx.log.info("finished: {}{}{} ({:.1f} s)", to_string(ctx.summary.status), ctx.summary.message.empty() ? "" : ": ",
               ctx.summary.message, times.total_seconds);
  return result_of(ctx, summary, times, std::move(result));
}

namespace {
std::string finals_line(const std::map<std::string, double>& finals) {
  std::string line;
  for (const auto& [name, value] : finals)
    if (name.rfind("test_", 0) == 0) line += fmt::format(" {}={:.6g}", name, value);
  return line;
}
}  // namespace

ExperimentOutcome run_experiment(const std::string& file, const std::vector<std::string>& overrides,
                                 const RunOptions& options) {
  config::ComposeOptions compose_options;
  compose_options.multirun = options.multirun;
  compose_options.first_override_index = 1;
  const config::Node root = config::compose(file, overrides, compose_options);
  config::Experiment experiment = tasks::parse_experiment(root, file);
  experiment.overrides = overrides;
  PluginRegistry registry;
  scan_plugins(experiment, registry);
  ExperimentOutcome outcome;
  if (options.print_config) {
    outcome.config_text = config::to_yaml(run_config(experiment, registry));
    return outcome;
  }
  validate_experiment(experiment, registry);  // configuration errors: before any folder exists

  const std::string parent = options.out_dir.empty() ? experiment.output.dir : options.out_dir;
  if (experiment.sweep.empty() && (launcher_name(options, experiment.launcher) != "local" || options.dry_run))
    throw Error(fmt::format("{}: a launcher runs the points of a sweep and this experiment has none; for one run on "
                            "a cluster make it a sweep of one point: add the override ++sweep.seeds=[{}]",
                            file, experiment.seed));
  install_interrupt_handlers();
  if (!experiment.sweep.empty()) {
    SweepOrigin origin;
    origin.file = absolute_folder(file);
    origin.overrides = overrides;
    origin.multirun = options.multirun;
    const auto [folder, code] = run_sweep(experiment, registry, parent, options, origin);
    outcome.sweep = true;
    outcome.folder = options.dry_run ? "" : folder;  // a dry run made no folder
    outcome.exit_code = code;
    return outcome;
  }
  // Hydra's habit: the folder says what differs (the overrides as typed), bounded.
  const std::string label = overrides.empty() ? experiment.name : experiment.name + "-" + base::override_dirname(overrides);
  const std::string stem = timestamp_for_folder() + "-" + base::folder_name_part(label, 160);
  outcome.run = run_one(experiment, registry, parent, stem, !options.quiet, interrupt_flag());
  outcome.folder = outcome.run.folder;
  outcome.exit_code = exit_code(outcome.run);
  return outcome;
}

int run_experiment_file(const std::string& file, const std::vector<std::string>& overrides, const RunOptions& options) {
  const ExperimentOutcome outcome = run_experiment(file, overrides, options);
  if (options.print_config) {
    fmt::print("{}", outcome.config_text);
    return 0;
  }
  if (outcome.sweep) {
    if (!outcome.folder.empty()) fmt::print("{}\n", outcome.folder);
    return outcome.exit_code;
  }
  const RunResult& result = outcome.run;
  if (options.quiet)  // the log's warnings were not echoed
    for (const std::string& warning : result.warnings) fmt::print(stderr, "colearn: warning: {}\n", warning);
  if (result.status == RunStatus::Interrupted || result.status == RunStatus::Preempted) fmt::print(stderr, "colearn: {}\n", result.message);
  else if (result.status != RunStatus::Completed) fmt::print(stderr, "colearn: error: {}\n", result.message);
  if (!options.quiet) fmt::print("{}:{}\n", to_string(result.status), finals_line(result.final_metrics));
  fmt::print("{}\n", result.folder);
  std::fflush(stdout);
  return outcome.exit_code;
}

}  // namespace colearn::host::run
