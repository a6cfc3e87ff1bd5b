#include "host/run/files/summary.hpp"

#include <cmath>

#include "colearn/version.hpp"

namespace colearn::host::run {

namespace {
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json number_map(const std::map<std::string, double>& values) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, v] : values) out[name] = number(v);
  return out;
}
}  // namespace

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::Completed: return "completed";
    case RunStatus::Failed: return "failed";
    case RunStatus::Interrupted: return "interrupted";
    case RunStatus::Diverged: return "diverged";
    case RunStatus::Preempted: return "preempted";
  }
  return "unknown";
}

nlohmann::json summary_json(const RunContext& ctx, const RunTimes& times) {
  const RunSummary& s = ctx.summary;
  const config::Experiment& e = ctx.experiment;
  nlohmann::json j;
  j["status"] = to_string(s.status);
  j["message"] = s.message;
  j["experiment"] = {{"name", e.name}, {"file", e.file}, {"description", e.description}, {"task", e.task}};
  j["seed"] = e.seed;
  j["dataset"] = s.dataset_description;
  j["final"] = number_map(s.final_metrics);
  j["best"] = number_map(s.best);

  nlohmann::json phases = nlohmann::json::object();
  double trained_seconds = 0.0;
  std::uint64_t samples = 0;
  for (const auto& [phase, t] : s.phase_timings) {
    phases[phase] = {{"seconds", t.seconds},
                     {"samples", t.samples},
                     {"samples_per_s", number(t.seconds > 0 ? static_cast<double>(t.samples) / t.seconds : NAN)}};
    trained_seconds += t.seconds;
    samples += t.samples;
  }
  j["timings"] = {{"total_seconds", times.total_seconds},
                  {"phases", phases},
                  {"samples", samples},
                  {"samples_per_s", number(trained_seconds > 0 ? static_cast<double>(samples) / trained_seconds : NAN)}};

  nlohmann::json plugins = nlohmann::json::object();
  for (const auto& [role, record] : s.plugins_used)
    if (record) plugins[role] = {{"name", record->name}, {"version", record->version}, {"path", record->path}};
  j["versions"] = {{"colearn", framework_version()}, {"api", COLEARN_API_VERSION}, {"abi", COLEARN_ABI_TAG},
                   {"plugins", plugins}};

  nlohmann::json convergence = nlohmann::json::object();
  for (const auto& [name, c] : s.convergence)
    convergence[name] = {{"min", number(c.min_value)},
                         {"violating_steps", c.violating_steps},
                         {"steps_checked", c.steps_checked},
                         {"held", c.held()}};
  j["convergence"] = convergence;
  if (!s.convergence.empty()) {
    // One answer to "did the condition hold at every step of this run, for every certificate?",
    // also in `final` (1/0) so that sweep tables average it over seeds.
    bool all_held = true;
    for (const auto& entry : s.convergence) all_held = all_held && entry.second.held();
    j["convergence_held"] = all_held;
    j["final"]["convergence_held"] = all_held ? 1 : 0;
  }
  j["provenance"] = s.provenance;
  j["headline"] = s.headline;
  j["warnings"] = s.warnings;
  j["started"] = times.started;
  j["finished"] = times.finished;
  j["run_dir"] = ctx.folder.path();
  for (const auto& [key, value] : s.extra.items())
    if (!j.contains(key)) j[key] = value;
  return j;
}

}  // namespace colearn::host::run
