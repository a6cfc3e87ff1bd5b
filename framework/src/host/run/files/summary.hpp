// summary.json of a run.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "host/run/run_context.hpp"

namespace colearn::host::run {

/// Wall-clock facts the runner adds to a task's RunSummary.
struct RunTimes {
  std::string started, finished;  // ISO 8601 local time with offset
  double total_seconds = 0.0;
};

/// The summary.json document: status, message, experiment, seed, dataset, final, best,
/// timings (total, per phase with samples/s), versions (colearn and each plugin used),
/// convergence (per certificate: min, violating_steps, steps_checked, held), warnings,
/// started/finished, then the task's extra sections. Non-finite numbers become null.
nlohmann::json summary_json(const RunContext& ctx, const RunTimes& times);

}  // namespace colearn::host::run
