// colearn: the command line. Subcommands run, validate, plugins, report, help; see
// `colearn help` and docs/experiments.md ("Command line").
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "colearn/version.hpp"
#include "host/config/experiment.hpp"
#include "host/tasks/control/kinematics_command.hpp"
#include "host/plugin/listing.hpp"
#include "host/plugin/registry.hpp"
#include "host/run/plugins/plugin_build.hpp"
#include "host/report/report.hpp"
#include "host/engine/runner.hpp"

namespace {

namespace run = colearn::host::run;

constexpr int kUsageError = 2;

const char* const kUsage = R"(usage: colearn <command> [arguments]

commands:
  run FILE [KEY=VALUE ...] [--out DIR] [-j N] [--quiet]
        Runs the experiment FILE (with overrides, e.g. learner.params.l0=0.02 or
        learner=sgd) into a new run folder <output.dir or DIR>/<YYYYmmdd-HHMMSS>-<name>.
        With a `sweep:` section, runs every point (N at a time) into a sweep folder.
        The folder is the last line printed on stdout. Exit: 0 completed, 1 failed or
        diverged, 2 configuration error, 130 interrupted (Ctrl-C; twice to quit now).
  validate FILE [KEY=VALUE ...]
        Composes and checks FILE and its plugins' parameters without loading data.
        Prints "FILE: ok" (exit 0) or the first error (exit 2).
  plugins [--json]
        Lists the plugins found (and libraries refused, with the reason).
  report PATH... [--reference FILE] [--format md|csv]
        Table of the final metrics of run folders (a sweep folder stands for its runs),
        optionally beside reference numbers (docs/experiments.md).
  kinematics q=Q0,..,Q5 [--plant NAME] [PARAM=VALUE ...]
        Prints the plant's model at joint angles q as JSON {q, x, J} (J row-major),
        to check it against another tool (docs/robot.md).
  help, --help    This text.
  --version       Version of colearn and of its plugin API.

environment: COLEARN_PLUGIN_PATH (extra plugin folders, ':'-separated),
             COLEARN_DATA_DIR (data cache, default <source>/data).
)";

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

int command_run(const std::vector<std::string>& args) {
  std::string file;
  std::vector<std::string> overrides;
  run::RunOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--out" || a.rfind("--out=", 0) == 0) options.out_dir = option_value(args, i, "--out");
    else if (a == "-j" || a == "--jobs") options.jobs = parse_jobs(option_value(args, i, a));
    else if (a.rfind("--jobs=", 0) == 0) options.jobs = parse_jobs(a.substr(7));
    else if (a.rfind("-j", 0) == 0 && a.size() > 2) options.jobs = parse_jobs(a.substr(2));
    else if (a == "--quiet" || a == "-q") options.quiet = true;
    else if (is_flag(a)) throw UsageError(fmt::format("run: unknown option '{}'", a));
    else if (file.empty()) file = a;
    else overrides.push_back(a);
  }
  if (file.empty()) throw UsageError("run: expected an experiment FILE");
  return run::run_experiment_file(file, overrides, options);
}

int command_validate(const std::vector<std::string>& args) {
  std::string file;
  std::vector<std::string> overrides;
  for (const std::string& a : args) {
    if (is_flag(a)) throw UsageError(fmt::format("validate: unknown option '{}'", a));
    if (file.empty()) file = a;
    else overrides.push_back(a);
  }
  if (file.empty()) throw UsageError("validate: expected an experiment FILE");
  const auto root = colearn::host::config::compose(file, overrides);
  const auto experiment = colearn::host::config::parse_experiment(root, file);
  colearn::host::PluginRegistry registry;
  run::scan_plugins(experiment, registry);
  run::validate_experiment(experiment, registry);
  fmt::print("{}: ok\n", file);
  return 0;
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

int command_report(const std::vector<std::string>& args) {
  run::ReportOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--reference" || a.rfind("--reference=", 0) == 0) options.reference = option_value(args, i, "--reference");
    else if (a == "--format" || a.rfind("--format=", 0) == 0) options.format = option_value(args, i, "--format");
    else if (is_flag(a)) throw UsageError(fmt::format("report: unknown option '{}'", a));
    else options.paths.push_back(a);
  }
  if (options.paths.empty()) throw UsageError("report: expected at least one run or sweep folder");
  fmt::print("{}", run::make_report(options));
  return 0;
}

int dispatch(const std::vector<std::string>& argv) {
  if (argv.empty()) {
    fmt::print(stderr, "{}", kUsage);
    return kUsageError;
  }
  const std::string& command = argv[0];
  const std::vector<std::string> args(argv.begin() + 1, argv.end());
  if (command == "help" || command == "--help" || command == "-h") {
    fmt::print("{}", kUsage);
    return 0;
  }
  if (command == "--version" || command == "version") {
    fmt::print("colearn {} (plugin API {}, {})\n", colearn::framework_version(), COLEARN_API_VERSION, COLEARN_ABI_TAG);
    return 0;
  }
  if (command == "run") return command_run(args);
  if (command == "validate") return command_validate(args);
  if (command == "plugins") return command_plugins(args);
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
