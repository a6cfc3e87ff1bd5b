// colearn eval: a run's model.ckpt evaluated by the task that trained it, into RUN/eval/<stamp>/.
#include "host/engine/eval.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "colearn/error.hpp"
#include "colearn/version.hpp"
#include "host/config/compose.hpp"
#include "host/config/node.hpp"
#include "host/config/yaml_text.hpp"
#include "host/config/resolve.hpp"
#include "host/engine/runner.hpp"
#include "host/run/files/metrics_table.hpp"
#include "host/report/report.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/files/run_state.hpp"
#include "host/run/state/model_file.hpp"
#include "host/tasks/registry.hpp"

namespace colearn::host::run {

namespace {

/// The run's resolved config with the overrides applied; its own init_from and sweep
/// dropped (the model evaluated is the run's).
config::Experiment eval_experiment(const SavedModel& model, const std::vector<std::string>& overrides) {
  config::Node root = config::load_yaml_string(model.config, model.path + " (model.config)");
  root.erase("init_from");
  root.erase("sweep");
  root = config::apply_overrides(std::move(root), model.experiment_file, overrides, 1);
  config::Experiment experiment = tasks::parse_experiment(root, model.experiment_file);
  experiment.resolved = root;
  return experiment;
}

nlohmann::json eval_summary(const SavedModel& model, const std::string& run_folder, const config::Experiment& e,
                            const std::vector<std::string>& overrides, const tasks::ModelEvaluation& result) {
  nlohmann::json metrics = nlohmann::json::object();
  for (const auto& [name, value] : result.metrics) metrics[name] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
  nlohmann::json j = {{"status", "completed"},     {"colearn", framework_version()}, {"run", run_folder},
                      {"model", model.path},       {"task", e.task},                 {"overrides", overrides},
                      {"learner", e.learner.plugin}, {"metrics", std::move(metrics)}};
  for (const auto& [key, value] : result.summary.items()) j[key] = value;
  j["finished"] = timestamp_iso8601();
  return j;
}

}  // namespace

int eval_run(const std::string& run_folder, const std::vector<std::string>& overrides) {
  const std::string folder = absolute_folder(run_folder);
  const SavedModel model = read_model(folder);
  const config::Experiment experiment = eval_experiment(model, overrides);
  PluginRegistry registry;
  scan_plugins(experiment, registry);
  const tasks::ModelEvaluation result =
      tasks::find(experiment.task).evaluate(model, experiment, registry, host_context_for(experiment, ""));

  const RunFolder out(create_unique_folder((std::filesystem::path(folder) / "eval").string(), timestamp_for_folder()));
  out.write_file_atomic("config.yaml", config::to_yaml(run_config(experiment, registry)));
  std::vector<std::string> columns;
  std::vector<MetricsTable::Cell> row;
  for (const auto& [name, value] : result.metrics) {
    columns.push_back(name);
    row.emplace_back(value);
  }
  MetricsTable table(columns);
  table.append(std::move(row));
  table.write(out, "metrics.csv");
  for (const auto& [name, content] : result.files) out.write_file_atomic(name, content);
  write_summary(out.file("summary.json"), eval_summary(model, folder, experiment, overrides, result));
  try {  // its results page, as every run folder has; a page never fails the evaluation
    report::write_html_report({}, out.path());
  } catch (const std::exception& error) {
    fmt::print(stderr, "colearn: eval: report.html: {}\n", error.what());
  }
  for (const auto& [name, value] : result.metrics) fmt::print("{}={}\n", name, value);
  fmt::print("{}\n", out.path());
  std::fflush(stdout);
  return 0;
}

}  // namespace colearn::host::run
