// The supervised training loop: epochs over a dataset, one learner step per sample.
#include "host/run/training/training_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "colearn/error.hpp"
#include "colearn/random.hpp"
#include "host/base/elapsed.hpp"
#include "host/base/text.hpp"
#include "host/config/node.hpp"
#include "host/run/building/plugin_build.hpp"
#include "host/run/state/training_state.hpp"
#include "host/run/training/evaluation.hpp"
#include "host/run/training/step_observer.hpp"
#include "host/run/state/resumable_loop.hpp"

namespace colearn::host::run {

namespace {

using Clock = base::SteadyClock;
using base::seconds_since;
using base::starts_with;

}  // namespace

void check_schedule_phases(const Learner& learner, const std::vector<config::Phase>& phases) {
  const std::vector<std::string> accepted = learner.phases();
  for (const config::Phase& phase : phases) {
    if (std::find(accepted.begin(), accepted.end(), phase.phase) == accepted.end())
      throw config::LocatedError(phase.where, fmt::format("schedule phase '{}' is not a phase of this learner; it accepts: {}",
                                                          phase.phase, fmt::join(accepted, ", ")));
  }
}

namespace {

/// Column layout of the metrics table, with the index of each group's first column.
struct Layout {
  std::vector<std::string> columns;
  std::size_t train_acc = 0, test_acc = 0, train_mse = 0, test_mse = 0, diagnostics = 0, timing = 0;
  bool has_accuracy = false, has_train = false, has_test = false;
};

Layout make_layout(const std::vector<std::string>& outputs, const std::vector<DiagnosticSpec>& diagnostics,
                   bool classification, bool train_metrics, bool has_test) {
  Layout l;
  l.has_accuracy = classification;
  l.has_train = train_metrics;
  l.has_test = has_test;
  l.columns = {"phase", "epoch", "phase_epoch", "samples"};
  auto group = [&](std::size_t& first, bool wanted, const char* prefix) {
    first = l.columns.size();
    if (!wanted) return;
    for (const auto& o : outputs) l.columns.push_back(prefix + o);
  };
  group(l.train_acc, classification && train_metrics, "train_acc_");
  group(l.test_acc, classification && has_test, "test_acc_");
  group(l.train_mse, train_metrics, "train_mse_");
  group(l.test_mse, has_test, "test_mse_");
  l.diagnostics = l.columns.size();
  for (const auto& d : diagnostics) l.columns.push_back(d.name);
  l.timing = l.columns.size();
  l.columns.push_back("epoch_seconds");
  l.columns.push_back("samples_per_s");
  return l;
}

std::string first_non_finite(const Eigen::VectorXd& values, const std::vector<std::string>& outputs) {
  for (Eigen::Index o = 0; o < values.size(); ++o)
    if (!std::isfinite(values(o))) return outputs[static_cast<std::size_t>(o)];
  return "";
}

/// finals (the last evaluated row) and best (max accuracy, min MSE over evaluated rows).
void record_results(const MetricsTable& table, const Layout& layout, std::ptrdiff_t last_evaluated_row,
                    const std::string& prefix, RunSummary& summary) {
  if (table.size() == 0) return;
  const std::size_t final_row =
      last_evaluated_row >= 0 ? static_cast<std::size_t>(last_evaluated_row) : table.size() - 1;
  const auto& columns = table.columns();
  for (std::size_t c = 1; c < layout.timing; ++c) {  // skip "phase" (text) and the timing columns
    if (columns[c] == "phase_epoch") continue;
    const double v = table.number(final_row, c);
    if (std::isfinite(v)) summary.final_metrics[prefix + columns[c]] = v;
  }
  for (std::size_t c = layout.train_acc; c < layout.diagnostics; ++c) {
    const bool accuracy = starts_with(columns[c], "train_acc_") || starts_with(columns[c], "test_acc_");
    double best = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t row = 0; row < table.size(); ++row) {
      const double v = table.number(row, c);
      if (!std::isfinite(v)) continue;
      if (std::isnan(best) || (accuracy ? v > best : v < best)) best = v;
    }
    if (!std::isnan(best)) summary.best[prefix + columns[c]] = best;
  }
}

std::size_t limited(std::size_t available, std::size_t limit) {
  return limit == 0 ? available : std::min(available, limit);
}

std::string epoch_line(const config::Phase& phase, int phase_epoch, int epoch, const MetricsTable& table,
                       const Layout& layout, double seconds, double rate) {
  std::string line = fmt::format("{} epoch {}/{} (run epoch {}):", phase.phase, phase_epoch, phase.epochs, epoch);
  const auto& row = table.rows().back();
  for (std::size_t c = layout.train_acc; c < layout.diagnostics; ++c)
    if (const double* v = std::get_if<double>(&row[c]); v && !std::isnan(*v))
      line += fmt::format(" {}={:.6g}", table.columns()[c], *v);
  return line + fmt::format(" ({:.2f} s, {:.0f} samples/s)", seconds, rate);
}

}  // namespace

ProblemShape problem_shape(const DatasetInfo& info) {
  ProblemShape shape;
  shape.input_dim = info.input_dim;
  shape.target_dim = info.target_dim;
  shape.regressor_dim = info.regressor_dim;
  shape.num_classes = info.num_classes;
  return shape;
}

TrainingPlan TrainingPlan::from_experiment(const config::Experiment& experiment) {
  TrainingPlan plan;
  plan.phases = experiment.schedule.phases;
  plan.shuffle = experiment.schedule.shuffle;
  plan.limit_train = experiment.schedule.limit_train;
  plan.limit_test = experiment.schedule.limit_test;
  plan.train_metrics = experiment.evaluation.train_metrics;
  plan.evaluate_every = std::max(1, experiment.evaluation.every_epochs);
  plan.seed = experiment.seed;
  plan.evaluate_start = !experiment.init_from.empty();
  return plan;
}

namespace {

/// Why an epoch stopped early (Completed: it did not).
struct EpochStop {
  RunStatus status = RunStatus::Completed;
  std::string why;
  void set(RunStatus s, std::string message) {
    if (status != RunStatus::Completed) return;  // the first reason stands
    status = s;
    why = std::move(message);
  }
};

/// One train_supervised() call: the buffers of the per-sample loop (allocated once), the
/// table it writes, and where it is in the schedule.
class SupervisedTraining {
 public:
  SupervisedTraining(RunContext& ctx, Learner& learner, const Dataset& dataset, const TrainingPlan& plan)
      : ctx_(ctx),
        learner_(learner),
        dataset_(dataset),
        plan_(plan),
        shape_(problem_shape(dataset.info())),
        n_train_(limited(dataset.size(Split::Train), plan.limit_train)),
        n_test_(limited(dataset.size(Split::Test), plan.limit_test)),
        outputs_(learner.output_names()),
        specs_(learner.diagnostics()),
        layout_(make_layout(outputs_, specs_, shape_.num_classes > 0, plan.train_metrics, n_test_ > 0)),
        input_(shape_.input_dim),
        target_(shape_.target_dim),
        regressor_(shape_.regressor_dim),
        diagnostics_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(specs_.size()))),
        sample_(input_, target_, regressor_),
        folded_(specs_),
        observer_(specs_, &ctx.interrupted),
        evaluator_(shape_, outputs_.size()),
        order_(n_train_),
        rng_(mix_seed(plan.seed)),
        carry_{at_, rng_, order_, folded_, observer_.records(), outcome_.metrics} {
    if (n_train_ == 0) throw Error("the dataset has no training samples (or schedule.limit_train selects none)");
    std::iota(order_.begin(), order_.end(), std::size_t{0});
  }

  TrainingOutcome run();

 private:
  /// Continues where a resumed run's checkpoint left off (ctx.resume), if it has a position.
  void resume_if_asked();
  /// Phase plan_.phases[p]; `resumed_at`: where the loop started (a resumed run may start
  /// inside this phase, even inside one of its epochs).
  void run_phase(std::size_t p, const TrainingPosition& resumed_at);
  /// One epoch: the per-sample loop, evaluation, one metrics row. Returns how it stopped.
  /// `mid_epoch`: continue the epoch a checkpoint was written in (its shuffle, partial
  /// folds and step count restored) instead of beginning one.
  EpochStop run_epoch(const config::Phase& phase, int phase_epoch, bool mid_epoch);
  void train_epoch(const config::Phase& phase, int phase_epoch, EpochStop& stop);
  /// The current epoch's training time so far, as a checkpoint carries it.
  void note_epoch_seconds() { at_.epoch_train_seconds = seconds_before_ + seconds_since(epoch_start_); }
  /// The evaluation of one row: train split (if wanted), test split (if any).
  void evaluate_row(const config::Phase& phase, int phase_epoch, std::vector<MetricsTable::Cell>& row,
                    EpochStop& stop);
  /// plan_.evaluate_start: the row of the learner as it starts (not again when resumed).
  void evaluate_start();
  void evaluate(Split split, std::size_t count, bool accuracy_wanted, std::size_t acc_first, std::size_t mse_first,
                const config::Phase& phase, int phase_epoch, std::vector<MetricsTable::Cell>& row, EpochStop& stop);
  std::string where(const config::Phase& phase, int phase_epoch) const {
    return fmt::format("phase '{}', epoch {} (run epoch {})", phase.phase, phase_epoch, at_.epoch);
  }

  RunContext& ctx_;
  Learner& learner_;
  const Dataset& dataset_;
  const TrainingPlan& plan_;
  const ProblemShape shape_;
  const std::size_t n_train_, n_test_;
  const std::vector<std::string> outputs_;
  const std::vector<DiagnosticSpec>& specs_;
  const Layout layout_;
  Eigen::VectorXd input_, target_, regressor_, diagnostics_;
  const TrainingSample sample_;
  DiagnosticFolder folded_;
  StepObserver observer_;
  Evaluator evaluator_;
  std::vector<std::size_t> order_;
  std::mt19937_64 rng_;
  TrainingOutcome outcome_;
  TrainingPosition at_;  // where the loop is: saved in and restored from the run checkpoint
  const TrainingCarry carry_;
  Clock::time_point epoch_start_;
  double seconds_before_ = 0.0;  // the current epoch's training time before a resume
  ResumableLoop* resumable_ = nullptr;  // run()'s, while it runs
};

void SupervisedTraining::resume_if_asked() {
  if (!ctx_.resume || !has_training_state(*ctx_.resume)) return;
  load_training_state(*ctx_.resume, carry_, plan_.phases);
  outcome_.metrics.write(ctx_.folder, plan_.metrics_file);  // drops a partial row written after the checkpoint
  ctx_.log.info("resuming at run epoch {} ({} of its samples done)", at_.epoch + (at_.epoch_finished ? 1 : 0),
                at_.epoch_finished ? 0 : at_.steps);
}

TrainingOutcome SupervisedTraining::run() {
  outcome_.metrics = MetricsTable(layout_.columns);
  outcome_.metrics.write(ctx_.folder, plan_.metrics_file);  // the header, even if epoch 1 fails
  resume_if_asked();
  ResumableLoop resumable(
      &ctx_.checkpoints, [this](CheckpointWriter& out) { save_training_state(out, carry_); },
      [this] { note_epoch_seconds(); });
  resumable_ = &resumable;
  ctx_.log.info("training on {} of {} train samples, evaluating on {} test samples; outputs: {}; diagnostics: {}",
                n_train_, dataset_.size(Split::Train), n_test_, fmt::join(outputs_, ", "), specs_.size());
  std::size_t total_steps = 0;
  for (const config::Phase& phase : plan_.phases)
    total_steps += n_train_ * static_cast<std::size_t>(std::max(0, phase.epochs));
  ctx_.progress.start("", total_steps, "samples");
  const auto run_start = Clock::now();
  evaluate_start();
  const TrainingPosition resumed_at = at_;
  for (std::size_t p = resumed_at.phase_index; p < plan_.phases.size(); ++p) {
    if (outcome_.status != RunStatus::Completed) break;
    if (plan_.phases[p].epochs <= 0) continue;  // a phase switched off (e.g. by an override)
    run_phase(p, resumed_at);
  }
  resumable_ = nullptr;
  outcome_.epochs_done = at_.epochs_done;
  ctx_.progress.finish();
  outcome_.seconds = seconds_since(run_start);
  record_results(outcome_.metrics, layout_, static_cast<std::ptrdiff_t>(at_.last_evaluated_row), plan_.summary_prefix,
                 ctx_.summary);
  ctx_.summary.final_metrics[plan_.summary_prefix + "epochs_completed"] = outcome_.epochs_done;
  observer_.merge_into(ctx_.summary);
  return std::move(outcome_);
}

void SupervisedTraining::run_phase(std::size_t p, const TrainingPosition& resumed_at) {
  const config::Phase& phase = plan_.phases[p];
  // A checkpoint inside this phase was written after its begin_phase(); the learner's
  // state carries the phase, and a second begin_phase() could reset what it started.
  const bool continuing = p == resumed_at.phase_index && resumed_at.phase_epoch > 0;
  if (!continuing) learner_.begin_phase(phase.phase);
  ctx_.log.info("phase {}: {} epoch(s)", phase.phase, phase.epochs);
  at_.phase_index = p;
  const int first = continuing ? resumed_at.phase_epoch + (resumed_at.epoch_finished ? 1 : 0) : 1;
  for (int phase_epoch = first; phase_epoch <= phase.epochs; ++phase_epoch) {
    const bool mid_epoch = continuing && phase_epoch == resumed_at.phase_epoch && !resumed_at.epoch_finished;
    const EpochStop stop = run_epoch(phase, phase_epoch, mid_epoch);
    if (stop.status != RunStatus::Completed) {
      outcome_.status = stop.status;
      outcome_.message = stop.why;
      ctx_.log.warn(stop.why);
      ctx_.summary.stop(stop.status, stop.why);
      return;
    }
    ++at_.epochs_done;
    at_.epoch_finished = true;
    ctx_.checkpoints.epoch_end();
  }
}

void SupervisedTraining::train_epoch(const config::Phase& phase, int phase_epoch, EpochStop& stop) {
  std::size_t& steps = at_.steps;  // of this epoch: a resumed epoch starts past zero
  while (steps < n_train_) {
    if (!resumable_->proceed(steps, observer_.interrupt_requested())) {  // resume continues with this sample
      stop.set(RunStatus::Interrupted, fmt::format("interrupted in {}, after {} of {} samples",
                                                   where(phase, phase_epoch), steps, n_train_));
      break;
    }
    const std::size_t index = order_[steps];
    dataset_.input(Split::Train, index, input_);
    dataset_.target(Split::Train, index, target_);
    if (shape_.regressor_dim > 0) dataset_.regressor(Split::Train, index, regressor_);
    const StepStatus status = learner_.step(sample_, diagnostics_);
    ++steps;
    folded_.add(diagnostics_);
    if (!observer_.observe(status, diagnostics_)) {
      stop.set(RunStatus::Diverged, fmt::format("diverged (non-finite error or weights) in {}, at sample {} of the "
                                                "epoch (training index {})",
                                                where(phase, phase_epoch), steps - 1, index));
      break;
    }
    ctx_.progress.update(at_.samples + steps);
  }
}

void SupervisedTraining::evaluate(Split split, std::size_t count, bool accuracy_wanted, std::size_t acc_first,
                                  std::size_t mse_first, const config::Phase& phase, int phase_epoch,
                                  std::vector<MetricsTable::Cell>& row, EpochStop& stop) {
  evaluator_.evaluate(learner_, dataset_, split, count);
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    if (accuracy_wanted) row[acc_first + o] = evaluator_.accuracy()(static_cast<Eigen::Index>(o));
    row[mse_first + o] = evaluator_.mse()(static_cast<Eigen::Index>(o));
  }
  const std::string bad = first_non_finite(evaluator_.mse(), outputs_);
  if (!bad.empty())
    stop.set(RunStatus::Diverged, fmt::format("diverged: evaluation on the {} split after {} gave a non-finite MSE "
                                              "for output '{}'",
                                              to_string(split), where(phase, phase_epoch), bad));
}

void SupervisedTraining::evaluate_row(const config::Phase& phase, int phase_epoch,
                                      std::vector<MetricsTable::Cell>& row, EpochStop& stop) {
  if (layout_.has_train)
    evaluate(Split::Train, n_train_, layout_.has_accuracy, layout_.train_acc, layout_.train_mse, phase, phase_epoch,
             row, stop);
  if (layout_.has_test)
    evaluate(Split::Test, n_test_, layout_.has_accuracy, layout_.test_acc, layout_.test_mse, phase, phase_epoch, row,
             stop);
}

void SupervisedTraining::evaluate_start() {
  if (!plan_.evaluate_start || outcome_.metrics.size() > 0 || at_.epoch > 0) return;
  static const config::Phase start{"init_from", 0, {}};
  std::vector<MetricsTable::Cell> row(layout_.columns.size(), std::numeric_limits<double>::quiet_NaN());
  row[0] = start.phase;
  row[1] = 0.0;
  row[2] = 0.0;
  row[3] = 0.0;
  EpochStop stop;
  const auto started = Clock::now();
  evaluate_row(start, 0, row, stop);
  row[layout_.timing] = seconds_since(started);
  row[layout_.timing + 1] = 0.0;
  outcome_.metrics.append(std::move(row));
  outcome_.metrics.write(ctx_.folder, plan_.metrics_file);
  ctx_.log.info(epoch_line(start, 0, 0, outcome_.metrics, layout_, seconds_since(started), 0.0));
  if (stop.status == RunStatus::Completed) {
    at_.last_evaluated_row = static_cast<std::int64_t>(outcome_.metrics.size()) - 1;
    return;
  }
  outcome_.status = stop.status;
  outcome_.message = stop.why;
  ctx_.log.warn(stop.why);
  ctx_.summary.stop(stop.status, stop.why);
}

EpochStop SupervisedTraining::run_epoch(const config::Phase& phase, int phase_epoch, bool mid_epoch) {
  if (!mid_epoch) {
    ++at_.epoch;
    if (plan_.shuffle) shuffle_in_place(order_, rng_);
    folded_.reset();
    at_.steps = 0;
    at_.epoch_train_seconds = 0.0;
  }
  at_.phase_epoch = phase_epoch;
  at_.epoch_finished = false;
  epoch_start_ = Clock::now();
  seconds_before_ = at_.epoch_train_seconds;
  if (ctx_.progress.active())
    ctx_.progress.set_label(fmt::format("{} epoch {}/{}", phase.phase, phase_epoch, phase.epochs));
  EpochStop stop;
  train_epoch(phase, phase_epoch, stop);
  const std::size_t steps = at_.steps;
  const double train_seconds = seconds_before_ + seconds_since(epoch_start_);
  at_.samples += steps;
  PhaseTiming& timing = ctx_.summary.phase_timings[plan_.summary_prefix + phase.phase];
  timing.samples += steps;
  outcome_.steps = at_.samples;

  std::vector<MetricsTable::Cell> row(layout_.columns.size(), std::numeric_limits<double>::quiet_NaN());
  row[0] = phase.phase;
  row[1] = static_cast<double>(at_.epoch);
  row[2] = static_cast<double>(phase_epoch);
  row[3] = static_cast<double>(at_.samples);
  bool evaluated = false;
  if (stop.status == RunStatus::Completed) {
    learner_.end_epoch();
    if (at_.epoch % plan_.evaluate_every == 0 || phase_epoch == phase.epochs) {
      evaluated = true;
      evaluate_row(phase, phase_epoch, row, stop);
    }
  }
  for (std::size_t i = 0; i < specs_.size(); ++i) row[layout_.diagnostics + i] = folded_.value(i);
  const double epoch_seconds = seconds_before_ + seconds_since(epoch_start_);
  const double rate = train_seconds > 0 ? static_cast<double>(steps) / train_seconds : 0.0;
  row[layout_.timing] = epoch_seconds;
  row[layout_.timing + 1] = rate;
  timing.seconds += epoch_seconds;
  outcome_.metrics.append(std::move(row));
  outcome_.metrics.write(ctx_.folder, plan_.metrics_file);
  if (evaluated && stop.status == RunStatus::Completed)
    at_.last_evaluated_row = static_cast<std::int64_t>(outcome_.metrics.size()) - 1;
  ctx_.log.info(epoch_line(phase, phase_epoch, at_.epoch, outcome_.metrics, layout_, epoch_seconds, rate));
  return stop;
}

}  // namespace

TrainingOutcome train_supervised(RunContext& ctx, Learner& learner, const Dataset& dataset, const TrainingPlan& plan) {
  check_schedule_phases(learner, plan.phases);
  return SupervisedTraining(ctx, learner, dataset, plan).run();
}

}  // namespace colearn::host::run
