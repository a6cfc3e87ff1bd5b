// colearn: the command line. Subcommands run, eval, validate, plugins, report, kinematics, help;
// see `colearn help`, `colearn VERB --help` and docs/experiments.md ("Command line").
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "colearn/version.hpp"
#include "host/config/compose.hpp"
#include "host/config/experiment.hpp"
#include "host/config/host_sections.hpp"
#include "host/config/launcher_settings.hpp"
#include "host/tasks/control/kinematics_command.hpp"
#include "host/registry/listing.hpp"
#include "host/registry/registry.hpp"
#include "host/run/building/plugin_build.hpp"
#include "host/report/report.hpp"
#include "host/engine/eval.hpp"
#include "host/engine/resume.hpp"
#include "host/engine/runner.hpp"
#include "host/engine/sweep.hpp"
#include "host/tasks/registry.hpp"

namespace {

namespace run = colearn::host::run;
namespace report = colearn::host::report;

constexpr int kUsageError = 2;

/// One subcommand: its usage line(s) and what it does, shown by `colearn help` (short) and
/// `colearn VERB --help` (all of it).
struct Verb {
  const char* name;
  const char* synopsis;  // arguments after the name
  const char* summary;   // one line for `colearn help`
  const char* details;   // the rest, for `colearn VERB --help`
};

const Verb kVerbs[] = {
    {"run",
     "FILE [KEY=VALUE ...] [-m] [--cfg] [--out DIR] [-j N] [--launcher local|slurm [--wait] [--dry-run]] [--quiet] "
     "| --manifest DIR --index I",
     "Runs an experiment (or its sweep) into a new run folder.",
     R"(  Runs the experiment FILE into a new run folder <output.dir or DIR>/<YYYYmmdd-HHMMSS>-<name>.
  With a `sweep:` section (or -m), runs every point (N at a time) into a sweep folder.
  The folder is the last line printed on stdout.

  overrides (applied in order after the file's defaults, as Hydra's):
    KEY=VALUE       set a key (VALUE is YAML), e.g. learner.params.l0=0.02 or seed=2
    GROUP=OPTION    choose a defaults group's option, e.g. learner=sgd
    +KEY=VALUE      add a key that is not set yet (an error if it is); +GROUP=OPTION adds a group
    ++KEY=VALUE     add or set a key
    ~KEY[=VALUE]    delete a key (with VALUE: only if it has that value)
  options:
    -m, --multirun  sweep without editing YAML: KEY=a,b,c or KEY=range(1,6) (1..5) becomes a
                    sweep axis; seed=1,2,3 gives the seeds; learner=sgd,collaborative sweeps a group
    --cfg           print the resolved configuration (every plugin default included) and exit
    --out DIR       parent folder of the run (default: the experiment's output.dir)
    -j N, --jobs N  sweep points run at once (default 1)
    -q, --quiet     no log echo and no progress line on stderr
    --launcher L    where a sweep's points run: local (this machine's thread pool, -j N; the
                    default) or slurm (job arrays; settings: launcher.KEY=VALUE overrides or a
                    `launcher:` section, docs/cluster.md). slurm submits and returns, printing
                    the job id(s) and the sweep folder
    --wait          with slurm: wait until every point has ended, write and print the table
    --dry-run       print what the launcher would do (for slurm: the batch script and the
                    sbatch commands); nothing is created or submitted
  colearn run --manifest DIR --index I runs point I (0-based) of the sweep folder DIR from its
  config in DIR/manifest.json (what a cluster launcher's array task does).
  exit: 0 completed, 1 failed or diverged, 2 configuration error (nothing was written),
        130 interrupted (Ctrl-C; twice to quit at once), 75 preempted (SIGUSR1).
  A run keeps a checkpoint (see colearn resume --help); run --manifest DIR --index I on a
  point whose folder holds the checkpoint of a preempted, interrupted or killed run resumes
  it there.
)"},
    {"sweep", "status DIR | resume DIR [-j N] [--launcher local|slurm [--wait]] [launcher.KEY=VALUE ...] [--quiet]",
     "Shows or continues a sweep from its folder.",
     R"(  status DIR   every point of the sweep folder DIR (from its manifest.json) with its status:
               completed, running, killed (its process is gone), failed, interrupted,
               diverged, queued (submitted to Slurm, with its job id) or pending (not
               started), and the counts. Read from the run folders, so it works for a sweep
               on a cluster too (no accounting needed).
  resume DIR   runs every point that is not completed or diverged, -j N at a time, and
               rewrites sweep.csv and sweep.md: a killed, interrupted or preempted point
               continues from its checkpoint in its folder (to the numbers of a point never
               stopped); a failed one, or one without a checkpoint, runs again, its earlier
               folder kept in DIR/attempts/. --launcher slurm submits those points as a new
               job array instead (points still queued in Slurm are left alone);
               launcher.KEY=VALUE changes a launcher setting for this resume. Refused
               (exit 2) when the experiment file with the
               sweep's overrides no longer composes to the configuration the sweep started
               with (config hash in manifest.json).
)"},
    {"resume", "RUN_FOLDER [--quiet]", "Continues a killed, interrupted or preempted run from its checkpoint.",
     R"(  Continues the run in RUN_FOLDER from its checkpoint.ckpt, in the same folder: the run ends
  with the metrics.csv and summary.json finals an uninterrupted run would have written, bit
  for bit (the timing columns aside). A run writes its checkpoint at every epoch end, every
  output.checkpoint_seconds (default 60) in between, and when it is interrupted (Ctrl-C,
  SIGTERM) or preempted (SIGUSR1: status preempted, exit code 75). Refused (exit 2) for a
  run that completed, diverged, is still running, or has no checkpoint.
  -q, --quiet     no log echo and no progress line on stderr
  exit: as for run (0 completed, 130 interrupted again, 75 preempted again).
)"},
    {"eval", "RUN_FOLDER [KEY=VALUE ...]", "Evaluates a finished run's trained model (its model.ckpt) again.",
     R"(  Loads the model RUN_FOLDER/model.ckpt (written when a run's training completes) and the
  run's resolved config, applies the overrides, and evaluates the model by the code the run
  used: a supervised run's on the dataset (its test, and train, metrics), a control run's by
  replaying the tracking (each mode of control.track.modes: frozen, and online from the
  model's weights), writing tracking_<mode>.csv and the tracking and chattering measures.
  With the run's own settings the numbers are the run's bit for bit. Writes config.yaml,
  metrics.csv and summary.json into a new folder RUN_FOLDER/eval/<YYYYmmdd-HHMMSS>/, prints
  each metric as NAME=VALUE and the folder as the last line.
  overrides (as for run): dataset.params.limit_test=1000, schedule.limit_test=500,
    evaluation.train_metrics=false, or GROUP=OPTION for another option of the experiment's
    config groups, e.g. dataset=fashion_mnist (the model must fit its sizes); for a control
    run e.g. plant.params.noise_q=0.001 or control.track.modes=[frozen].
  exit: 0 evaluated, 2 no model.ckpt in RUN_FOLDER, a bad override, data or a plant the
        model does not fit, or another learner (with the error as FILE:LINE:COL where it
        has one).
)"},
    {"validate", "FILE [KEY=VALUE ...] [-m]", "Checks an experiment without running it.",
     R"(  Composes and checks FILE and its overrides (as for run), then makes every check the
  task makes before its first step (plugins' parameters and constructors, data files, the
  task's own rules), writing nothing. Prints "FILE: ok" (exit 0) or the first error as
  FILE:LINE:COL (exit 2); `run` refuses the same files with the same message.
  -m, --multirun: accept sweep overrides (KEY=a,b,c) and check every point.
)"},
    {"plugins", "[--json]", "Lists the plugins found, their parameters and defaults.",
     R"(  Lists every plugin found on the search path with its parameters, types, ranges and
  defaults, and the libraries refused with the reason. --json: the same as JSON.
)"},
    {"keys", "[--json]", "Lists the experiment file's own keys (the host's and each task's sections).",
     R"(  Lists every section of an experiment file that the host reads itself (the top level,
  schedule, evaluation, output, sweep, and each task's settings such as control:) with its
  keys, types, ranges and defaults, as `colearn plugins` lists a plugin's parameters; a
  structured key (a plugin section, a nested section, a list of maps) shows its shape.
  --json: the same as JSON.
)"},
    {"report", "PATH... [--metrics LIST] [--at WHEN] [--sort COLUMN] [--group-by KEYS] [--format md|csv|json|html] [--html] [--reference FILE [--figures DIR]]",
     "Compares runs: their status, certificate, the keys that differ between them and their headline metrics.",
     R"(  One row per run under the PATHs (run folders, sweep folders, folders holding them, nested;
  a sweep's points named SWEEP/POINT): its status (killed when its process is gone), where
  its metrics come from (its final epoch; a run that did not finish: its last logged epoch),
  its convergence certificate (held, or VIOLATED at N of M steps), its warnings, the config
  keys whose values differ between the runs, and its headline metrics (declared by its
  task: test accuracy per output for classification, tracking RMS and chattering for control).
  A metric, --at, --sort or --group-by key that matches nothing is an error naming what exists.
    --metrics LIST   metrics instead of the headline ones: names separated by commas, '*'
                     matching any text (test_acc_*), or all; headline order kept
    --at WHEN        last (default: the final value), best (max accuracy, min MSE), min or max
                     over the epochs of metrics.csv, or epoch=N
    --sort COLUMN    sort by a column (a metric, a key, run, status, ...); -COLUMN descending
    --group-by KEYS  one row per value of these config keys (comma-separated): mean, sample
                     std and n of each metric over the group's completed runs (seeds)
    --format F       md (default), csv, json (csv and json: numbers in full precision) or
                     html (one self-contained page, links relative to the working directory)
    --html           write report.html into the one folder given (sortable, filterable
                     table, figures, links to each run's files; what --format html shows)
    --reference FILE the runs' means beside reference numbers instead (docs/experiments.md)
    --figures DIR    with --reference: draw the reference file's figures (ours beside its
                     numbers) into DIR/figures/ (PNG, SVG and the numbers drawn as CSV)
)"},
    {"kinematics", "q=Q0,.. [--plant NAME] [PARAM=VALUE ...]", "Prints a plant's model (x, J) as JSON.",
     R"(  Prints the plant's model at joint angles q (rad) as JSON {q, x, J} (J row-major), to check
  it against another tool (docs/robot.md). --plant NAME (default ur5e; mujoco: the MJCF
  UR5e); a plant with active_joints gets the first as many joints as q has unless
  active_joints=[...] is given; PARAM=VALUE: plant parameters, checked as in YAML.
)"},
};

const Verb* find_verb(const std::string& name) {
  for (const Verb& v : kVerbs)
    if (name == v.name) return &v;
  return nullptr;
}

std::string general_usage() {
  std::string text = "usage: colearn <command> [arguments]\n\ncommands:\n";
  for (const Verb& v : kVerbs) text += fmt::format("  {} {}\n        {}\n", v.name, v.synopsis, v.summary);
  text += R"(  help [COMMAND], --help    This text, or a command's own (also: colearn COMMAND --help).
  --version                 Version of colearn and of its plugin API.

environment: COLEARN_PLUGIN_PATH (extra plugin folders, ':'-separated),
             COLEARN_DATA_DIR (data cache, default <source>/data).
)";
  return text;
}

std::string verb_usage(const Verb& v) { return fmt::format("usage: colearn {} {}\n\n{}", v.name, v.synopsis, v.details); }

struct UsageError : colearn::Error {
  using colearn::Error::Error;
};

bool is_flag(const std::string& a) { return a.size() > 1 && a[0] == '-'; }

/// Value of an option given as "--out DIR" or "--out=DIR"; advances i.
std::string option_value(const std::vector<std::string>& args, std::size_t& i, const std::string& name) {
  const std::string& a = args[i];
  if (a.size() > name.size() && a.compare(0, name.size() + 1, name + "=") == 0) return a.substr(name.size() + 1);
  if (i + 1 >= args.size()) throw UsageError(fmt::format("{} needs a value", name));
  return args[++i];
}

int parse_jobs(const std::string& text) {
  char* end = nullptr;
  const long n = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < 1 || n > 1024)
    throw UsageError(fmt::format("-j: expected a number of parallel runs >= 1, got '{}'", text));
  return static_cast<int>(n);
}

/// A point index: a non-negative integer.
std::size_t parse_index(const std::string& text) {
  char* end = nullptr;
  const long long n = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < 0)
    throw UsageError(fmt::format("--index: expected a point number >= 0, got '{}'", text));
  return static_cast<std::size_t>(n);
}

/// --launcher NAME, checked against the launchers there are.
std::string launcher_option(const std::vector<std::string>& args, std::size_t& i) {
  const std::string name = option_value(args, i, "--launcher");
  try {
    colearn::host::config::check_launcher_name(name, "--launcher");
  } catch (const colearn::Error& e) {
    throw UsageError(e.what());
  }
  return name;
}

int command_run(const std::vector<std::string>& args) {
  std::string file, manifest;
  std::optional<std::size_t> index;
  std::vector<std::string> overrides;
  run::RunOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--manifest" || a.rfind("--manifest=", 0) == 0) manifest = option_value(args, i, "--manifest");
    else if (a == "--index" || a.rfind("--index=", 0) == 0) index = parse_index(option_value(args, i, "--index"));
    else if (a == "-m" || a == "--multirun") options.multirun = true;
    else if (a == "--cfg") options.print_config = true;
    else if (a == "--out" || a.rfind("--out=", 0) == 0) options.out_dir = option_value(args, i, "--out");
    else if (a == "-j" || a == "--jobs") options.jobs = parse_jobs(option_value(args, i, a));
    else if (a.rfind("--jobs=", 0) == 0) options.jobs = parse_jobs(a.substr(7));
    else if (a.rfind("-j", 0) == 0 && a.size() > 2) options.jobs = parse_jobs(a.substr(2));
    else if (a == "--quiet" || a == "-q") options.quiet = true;
    else if (a == "--launcher" || a.rfind("--launcher=", 0) == 0) options.launcher = launcher_option(args, i);
    else if (a == "--wait") options.wait = true;
    else if (a == "--dry-run") options.dry_run = true;
    else if (is_flag(a)) throw UsageError(fmt::format("run: unknown option '{}'", a));
    else if (file.empty()) file = a;
    else overrides.push_back(a);
  }
  if (!manifest.empty() || index) {
    if (manifest.empty() || !index) throw UsageError("run: --manifest DIR and --index I go together");
    if (!file.empty() || !overrides.empty())
      throw UsageError("run --manifest: the point's config is in the manifest; no FILE or overrides");
    if (!options.launcher.empty() || options.wait || options.dry_run)
      throw UsageError("run --manifest runs one point here; --launcher, --wait and --dry-run are for sweeps");
    return run::run_manifest_point(manifest, *index, options);
  }
  if (file.empty()) throw UsageError("run: expected an experiment FILE");
  return run::run_experiment_file(file, overrides, options);
}

int command_validate(const std::vector<std::string>& args) {
  std::string file;
  std::vector<std::string> overrides;
  colearn::host::config::ComposeOptions compose_options;
  for (const std::string& a : args) {
    if (a == "-m" || a == "--multirun") compose_options.multirun = true;
    else if (is_flag(a)) throw UsageError(fmt::format("validate: unknown option '{}'", a));
    else if (file.empty()) file = a;
    else overrides.push_back(a);
  }
  if (file.empty()) throw UsageError("validate: expected an experiment FILE");
  const auto root = colearn::host::config::compose(file, overrides, compose_options);
  const auto experiment = colearn::host::tasks::parse_experiment(root, file);
  colearn::host::PluginRegistry registry;
  run::scan_plugins(experiment, registry);
  run::validate_experiment(experiment, registry);
  fmt::print("{}: ok\n", file);
  return 0;
}

int command_sweep(const std::vector<std::string>& args) {
  if (args.empty()) throw UsageError("sweep: expected status DIR or resume DIR");
  const std::string& action = args[0];
  std::string folder;
  run::RunOptions options;
  std::vector<std::string> launcher_overrides;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--launcher" || a.rfind("--launcher=", 0) == 0) options.launcher = launcher_option(args, i);
    else if (a == "--wait") options.wait = true;
    else if (!is_flag(a) && a.find('=') != std::string::npos) launcher_overrides.push_back(a);
    else if (a == "-j" || a == "--jobs") options.jobs = parse_jobs(option_value(args, i, a));
    else if (a.rfind("--jobs=", 0) == 0) options.jobs = parse_jobs(a.substr(7));
    else if (a.rfind("-j", 0) == 0 && a.size() > 2) options.jobs = parse_jobs(a.substr(2));
    else if (a == "--quiet" || a == "-q") options.quiet = true;
    else if (is_flag(a)) throw UsageError(fmt::format("sweep: unknown option '{}'", a));
    else if (folder.empty()) folder = a;
    else throw UsageError(fmt::format("sweep {}: one sweep folder, got also '{}'", action, a));
  }
  if (folder.empty()) throw UsageError(fmt::format("sweep {}: expected a sweep folder DIR", action));
  if (action == "status") {
    if (!options.launcher.empty() || options.wait || !launcher_overrides.empty())
      throw UsageError("sweep status: --launcher, --wait and launcher settings are for resume");
    fmt::print("{}", run::sweep_status(folder));
    return 0;
  }
  if (action == "resume") return run::resume_sweep(folder, options, launcher_overrides);
  throw UsageError(fmt::format("sweep: unknown action '{}'; expected status or resume", action));
}

int command_resume(const std::vector<std::string>& args) {
  std::string folder;
  run::RunOptions options;
  for (const std::string& a : args) {
    if (a == "--quiet" || a == "-q") options.quiet = true;
    else if (is_flag(a)) throw UsageError(fmt::format("resume: unknown option '{}'", a));
    else if (folder.empty()) folder = a;
    else throw UsageError(fmt::format("resume: one run folder, got also '{}'", a));
  }
  if (folder.empty()) throw UsageError("resume: expected a RUN_FOLDER");
  return run::resume_run(folder, options);
}

int command_eval(const std::vector<std::string>& args) {
  std::string folder;
  std::vector<std::string> overrides;
  for (const std::string& a : args) {
    if (is_flag(a)) throw UsageError(fmt::format("eval: unknown option '{}'", a));
    if (folder.empty()) folder = a;
    else overrides.push_back(a);
  }
  if (folder.empty()) throw UsageError("eval: expected a RUN_FOLDER");
  return run::eval_run(folder, overrides);
}

int command_plugins(const std::vector<std::string>& args) {
  bool json = false;
  for (const std::string& a : args) {
    if (a == "--json") json = true;
    else throw UsageError(fmt::format("plugins: unknown argument '{}'", a));
  }
  colearn::host::PluginRegistry registry;
  registry.scan(colearn::host::PluginRegistry::default_search_path());
  if (json) fmt::print("{}\n", colearn::host::plugin_listing_json(registry).dump(2));
  else fmt::print("{}", colearn::host::format_plugin_listing(registry));
  return 0;
}

int command_keys(const std::vector<std::string>& args) {
  bool json = false;
  for (const std::string& a : args) {
    if (a == "--json") json = true;
    else throw UsageError(fmt::format("keys: unknown argument '{}'", a));
  }
  std::vector<colearn::host::config::HostSection> sections;
  for (const auto* section : colearn::host::config::host_sections()) sections.push_back(*section);
  for (const colearn::host::tasks::Task* task : colearn::host::tasks::all()) {
    // The task's own top-level keys, then its settings sections.
    const colearn::host::config::TaskSchema& schema = task->schema();
    colearn::host::config::HostSection own{"", fmt::format("the top level's keys of task: {}", schema.name), {}, {}};
    for (const auto& [name, kind] : schema.plugin_sections)
      own.structured.push_back({name, colearn::host::config::kPluginSectionShape,
                                fmt::format("the {} plugin (required)", colearn::to_string(kind))});
    for (const std::string& name : schema.settings_sections)
      own.structured.push_back({name, "section " + name, "the task's settings"});
    if (!own.structured.empty()) sections.push_back(std::move(own));
    for (colearn::host::config::HostSection section : task->settings()) {
      section.summary += fmt::format(" (task: {})", task->schema().name);
      sections.push_back(std::move(section));
    }
  }
  nlohmann::json listing = nlohmann::json::array();
  std::string text;
  for (const auto& section : sections) {
    nlohmann::json keys = nlohmann::json::array();
    text += fmt::format("{}: {}\n", section.name.empty() ? "(top level)" : section.name, section.summary);
    for (const auto& spec : section.specs) {
      text += "    " + colearn::host::parameter_line(spec) + "\n";
      keys.push_back(colearn::host::parameter_json(spec));
    }
    nlohmann::json structured = nlohmann::json::array();
    for (const auto& key : section.structured) {
      text += fmt::format("    {}: {}; {}\n", key.name, key.shape, key.doc);
      structured.push_back({{"name", key.name}, {"shape", key.shape}, {"doc", key.doc}});
    }
    listing.push_back({{"section", section.name}, {"summary", section.summary}, {"keys", std::move(keys)},
                       {"structured", std::move(structured)}});
  }
  if (json) fmt::print("{}\n", listing.dump(2));
  else fmt::print("{}", text);
  return 0;
}

/// "a,b,,c" -> {a, b, c}.
std::vector<std::string> comma_list(const std::string& list) {
  std::vector<std::string> items;
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t comma = list.find(',', start);
    const std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) items.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return items;
}

int command_report(const std::vector<std::string>& args) {
  report::ReportOptions options;
  bool html = false;  // --html: report.html written into the one folder given
  const auto named = [](const std::string& a, const char* option) {
    return a == option || a.rfind(std::string(option) + "=", 0) == 0;
  };
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (named(a, "--reference")) options.reference = option_value(args, i, "--reference");
    else if (named(a, "--figures")) options.figures_folder = option_value(args, i, "--figures");
    else if (named(a, "--format")) options.format = option_value(args, i, "--format");
    else if (named(a, "--metrics")) {
      options.metrics = comma_list(option_value(args, i, "--metrics"));
      if (options.metrics.empty()) throw UsageError("report: --metrics: expected metric names, e.g. test_acc_collab");
    } else if (named(a, "--group-by")) {
      options.group_by = comma_list(option_value(args, i, "--group-by"));
      if (options.group_by.empty()) throw UsageError("report: --group-by: expected config keys, e.g. learner.params.hidden");
    } else if (named(a, "--at")) options.at = option_value(args, i, "--at");
    else if (named(a, "--sort")) options.sort = option_value(args, i, "--sort");
    else if (a == "--html") html = true;
    else if (is_flag(a)) throw UsageError(fmt::format("report: unknown option '{}'", a));
    else options.paths.push_back(a);
  }
  if (options.paths.empty()) throw UsageError("report: expected at least one run or sweep folder");
  if (html) {
    if (options.paths.size() != 1 || !options.reference.empty())
      throw UsageError("report: --html writes report.html into the one folder given (for several: --format html > FILE); "
                       "it does not go with --reference");
    fmt::print("{}\n", report::write_html_report(options, options.paths[0]));
    return 0;
  }
  fmt::print("{}", report::make_report(options));
  return 0;
}

int dispatch(const std::vector<std::string>& argv) {
  if (argv.empty()) {
    fmt::print(stderr, "{}", general_usage());
    return kUsageError;
  }
  const std::string& command = argv[0];
  const std::vector<std::string> args(argv.begin() + 1, argv.end());
  if (command == "help" || command == "--help" || command == "-h") {
    if (args.empty()) {
      fmt::print("{}", general_usage());
      return 0;
    }
    const Verb* verb = find_verb(args[0]);
    if (!verb) throw UsageError(fmt::format("help: unknown command '{}'; try 'colearn help'", args[0]));
    fmt::print("{}", verb_usage(*verb));
    return 0;
  }
  if (const Verb* verb = find_verb(command)) {
    for (const std::string& a : args)
      if (a == "--help" || a == "-h") {
        fmt::print("{}", verb_usage(*verb));
        return 0;
      }
  }
  if (command == "--version" || command == "version") {
    fmt::print("colearn {} (plugin API {}, {})\n", colearn::framework_version(), COLEARN_API_VERSION, COLEARN_ABI_TAG);
    return 0;
  }
  if (command == "run") return command_run(args);
  if (command == "sweep") return command_sweep(args);
  if (command == "resume") return command_resume(args);
  if (command == "validate") return command_validate(args);
  if (command == "eval") return command_eval(args);
  if (command == "plugins") return command_plugins(args);
  if (command == "keys") return command_keys(args);
  if (command == "report") return command_report(args);
  if (command == "kinematics") return colearn::host::control::run_kinematics_command(args);
  throw UsageError(fmt::format("unknown command '{}'; try 'colearn help'", command));
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    return dispatch(args);
  } catch (const colearn::Error& error) {
    // Anything thrown out here happened before a run folder existed: the input's fault.
    std::fflush(stdout);
    fmt::print(stderr, "colearn: error: {}\n", error.what());
    return kUsageError;
  } catch (const std::exception& error) {
    std::fflush(stdout);
    fmt::print(stderr, "colearn: error: internal error: {}\n", error.what());
    return 1;
  }
}
