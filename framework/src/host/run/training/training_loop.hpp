// The supervised training loop: a run service of the tasks (host/tasks/): the supervised
// task's whole run, the control task's offline pretraining / fine-tuning on collected data.
//
// Per epoch: a seeded Fisher-Yates shuffle (unless disabled), one learner.step() per
// sample into preallocated buffers (no allocation per sample), diagnostics folded per
// their Aggregate, then learner.end_epoch(), evaluation (accuracy by argmax for
// classification, MSE per output; with a regressor the prediction is
// reshape(output, target_dim, r) * regressor, SPEC.md 6), one metrics row and an atomic
// rewrite of the metrics CSV.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "colearn/dataset.hpp"
#include "colearn/learner.hpp"
#include "host/config/experiment.hpp"
#include "host/run/files/metrics_table.hpp"
#include "host/run/run_context.hpp"

namespace colearn::host::run {

/// What to train: phases in order, data options, and where the table goes.
struct TrainingPlan {
  std::vector<config::Phase> phases;
  bool shuffle = true;
  std::size_t limit_train = 0;  // 0: all training samples
  std::size_t limit_test = 0;   // 0: all test samples
  bool train_metrics = true;    // evaluate on the training split too
  int evaluate_every = 1;       // epochs between evaluations (the last epoch always is)
  std::uint64_t seed = 1;       // shuffle seed (the learner was seeded by its setup())
  std::string metrics_file = "metrics.csv";
  /// Prefix for summary keys ("" for the main run; "offline_" for a control task's
  /// offline training so its finals do not clash with the tracking results).
  std::string summary_prefix;
  /// Evaluate the learner as it starts, before the first epoch, into a row of phase
  /// "init_from" (epoch 0): set when the learner starts from a trained model (init_from:).
  /// With no training epochs this row holds the run's finals.
  bool evaluate_start = false;

  /// The plan of an experiment's `schedule:` and `evaluation:` sections.
  static TrainingPlan from_experiment(const config::Experiment& experiment);
};

struct TrainingOutcome {
  RunStatus status = RunStatus::Completed;
  std::string message;
  int epochs_done = 0;
  std::uint64_t steps = 0;
  double seconds = 0.0;
  MetricsTable metrics;  // what was written to plan.metrics_file
};

/// ProblemShape from a dataset's info (input, target and regressor sizes, classes).
ProblemShape problem_shape(const DatasetInfo& info);

/// Checks every phase of a schedule against learner.phases(); throws
/// config::LocatedError at the phase listing the accepted ones.
void check_schedule_phases(const Learner& learner, const std::vector<config::Phase>& phases);

/// Trains `learner`, already set up for problem_shape(dataset.info()), on `dataset`.
/// Checks every phase against learner.phases() first (LocatedError at the phase's
/// location listing the accepted ones). Writes plan.metrics_file in ctx.folder after every
/// epoch; records finals/best (with plan.summary_prefix), phase timings and certificate
/// records into ctx.summary; logs to ctx.log. Diverged (StepStatus::NonFinite or NaN in
/// evaluation) and interrupted runs return with that status (and ctx.summary.stop()
/// called); colearn::Error from the plugins propagates.
TrainingOutcome train_supervised(RunContext& ctx, Learner& learner, const Dataset& dataset, const TrainingPlan& plan);

}  // namespace colearn::host::run
