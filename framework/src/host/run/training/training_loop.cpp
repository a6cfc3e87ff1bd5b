// The supervised training loop: epochs over a dataset, one learner step per sample.
#include "host/run/training/training_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "colearn/error.hpp"
#include "host/config/node.hpp"
#include "host/engine/memory_check.hpp"
#include "host/run/training/evaluation.hpp"
#include "host/run/plugins/plugin_build.hpp"
#include "colearn/random.hpp"

namespace colearn::host::run {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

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

/// Folds the run's certificate diagnostics into the summary's records (min over the
/// whole run, counts summed: the control task's offline and online stretches add up).
void merge_certificates(const std::vector<CertificateRecord>& records, RunSummary& summary) {
  for (const CertificateRecord& r : records) {
    CertificateRecord& into = summary.convergence[r.name];
    into.name = r.name;
    into.min_value = std::min(into.min_value, r.min_value);
    into.violating_steps += r.violating_steps;
    into.steps_checked += r.steps_checked;
  }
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
  return plan;
}

TrainingOutcome train_supervised(RunContext& ctx, Learner& learner, const Dataset& dataset, const TrainingPlan& plan) {
  check_schedule_phases(learner, plan.phases);
  const ProblemShape shape = problem_shape(dataset.info());
  const std::size_t n_train = limited(dataset.size(Split::Train), plan.limit_train);
  const std::size_t n_test = limited(dataset.size(Split::Test), plan.limit_test);
  if (n_train == 0) throw Error("the dataset has no training samples (or schedule.limit_train selects none)");

  const std::vector<std::string> outputs = learner.output_names();
  const std::vector<DiagnosticSpec>& diagnostic_specs = learner.diagnostics();
  const Layout layout = make_layout(outputs, diagnostic_specs, shape.num_classes > 0, plan.train_metrics, n_test > 0);
  TrainingOutcome outcome;
  outcome.metrics = MetricsTable(layout.columns);
  outcome.metrics.write(ctx.folder, plan.metrics_file);  // the header, even if epoch 1 fails

  // Every buffer of the per-sample loop, allocated once.
  Eigen::VectorXd input(shape.input_dim), target(shape.target_dim), regressor(shape.regressor_dim);
  Eigen::VectorXd diagnostics = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(diagnostic_specs.size()));
  const TrainingSample sample(input, target, regressor);
  DiagnosticFolder folded(diagnostic_specs);
  std::vector<Eigen::Index> certificate_columns;
  std::vector<CertificateRecord> certificates;
  for (std::size_t i = 0; i < diagnostic_specs.size(); ++i) {
    if (!diagnostic_specs[i].certificate) continue;
    certificate_columns.push_back(static_cast<Eigen::Index>(i));
    certificates.push_back(CertificateRecord{diagnostic_specs[i].name});
  }
  Evaluator evaluator(shape, outputs.size());
  std::vector<std::size_t> order(n_train);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 rng(mix_seed(plan.seed));

  ctx.log.info("training on {} of {} train samples, evaluating on {} test samples; outputs: {}; diagnostics: {}",
               n_train, dataset.size(Split::Train), n_test, fmt::join(outputs, ", "), diagnostic_specs.size());
  std::size_t total_steps = 0;
  for (const config::Phase& phase : plan.phases) total_steps += n_train * static_cast<std::size_t>(std::max(0, phase.epochs));
  ctx.progress.start("", total_steps, "samples");
  const auto run_start = Clock::now();
  int epoch = 0;
  std::uint64_t samples = 0;
  std::ptrdiff_t last_evaluated_row = -1;
  for (const config::Phase& phase : plan.phases) {
    if (outcome.status != RunStatus::Completed) break;
    if (phase.epochs <= 0) continue;  // a phase switched off (e.g. by an override)
    learner.begin_phase(phase.phase);
    ctx.log.info("phase {}: {} epoch(s)", phase.phase, phase.epochs);
    PhaseTiming& timing = ctx.summary.phase_timings[plan.summary_prefix + phase.phase];
    for (int phase_epoch = 1; phase_epoch <= phase.epochs; ++phase_epoch) {
      ++epoch;
      const auto epoch_start = Clock::now();
      if (plan.shuffle) shuffle_in_place(order, rng);
      folded.reset();
      if (ctx.progress.active())
        ctx.progress.set_label(fmt::format("{} epoch {}/{}", phase.phase, phase_epoch, phase.epochs));
      const std::uint64_t samples_before = samples;
      RunStatus stop = RunStatus::Completed;
      std::string why;
      std::size_t steps = 0;
      while (steps < n_train) {
        if (ctx.interrupt_requested()) {
          stop = RunStatus::Interrupted;
          why = fmt::format("interrupted in phase '{}', epoch {} (run epoch {}), after {} of {} samples", phase.phase,
                            phase_epoch, epoch, steps, n_train);
          break;
        }
        const std::size_t index = order[steps];
        dataset.input(Split::Train, index, input);
        dataset.target(Split::Train, index, target);
        if (shape.regressor_dim > 0) dataset.regressor(Split::Train, index, regressor);
        const StepStatus status = learner.step(sample, diagnostics);
        ++steps;
        folded.add(diagnostics);
        for (std::size_t k = 0; k < certificates.size(); ++k)
          certificates[k].observe(diagnostics(certificate_columns[k]));
        if (status == StepStatus::NonFinite) {
          stop = RunStatus::Diverged;
          why = fmt::format("diverged (non-finite error or weights) in phase '{}', epoch {} (run epoch {}), at sample "
                            "{} of the epoch (training index {})",
                            phase.phase, phase_epoch, epoch, steps - 1, index);
          break;
        }
        ctx.progress.update(samples_before + steps);
      }
      const double train_seconds = seconds_since(epoch_start);
      samples += steps;
      timing.samples += steps;
      outcome.steps += steps;

      std::vector<MetricsTable::Cell> row(layout.columns.size(), std::numeric_limits<double>::quiet_NaN());
      row[0] = phase.phase;
      row[1] = static_cast<double>(epoch);
      row[2] = static_cast<double>(phase_epoch);
      row[3] = static_cast<double>(samples);
      bool evaluated = false;
      if (stop == RunStatus::Completed) {
        learner.end_epoch();
        if (epoch % plan.evaluate_every == 0 || phase_epoch == phase.epochs) {
          evaluated = true;
          auto fill = [&](Split split, std::size_t count, bool accuracy_wanted, std::size_t acc_first,
                          std::size_t mse_first) {
            evaluator.evaluate(learner, dataset, split, count);
            for (std::size_t o = 0; o < outputs.size(); ++o) {
              if (accuracy_wanted) row[acc_first + o] = evaluator.accuracy()(static_cast<Eigen::Index>(o));
              row[mse_first + o] = evaluator.mse()(static_cast<Eigen::Index>(o));
            }
            const std::string bad = first_non_finite(evaluator.mse(), outputs);
            if (!bad.empty() && stop == RunStatus::Completed) {
              stop = RunStatus::Diverged;
              why = fmt::format("diverged: evaluation on the {} split after phase '{}', epoch {} (run epoch {}) gave a "
                                "non-finite MSE for output '{}'",
                                to_string(split), phase.phase, phase_epoch, epoch, bad);
            }
          };
          if (layout.has_train) fill(Split::Train, n_train, layout.has_accuracy, layout.train_acc, layout.train_mse);
          if (layout.has_test) fill(Split::Test, n_test, layout.has_accuracy, layout.test_acc, layout.test_mse);
        }
      }
      for (std::size_t i = 0; i < diagnostic_specs.size(); ++i) row[layout.diagnostics + i] = folded.value(i);
      const double epoch_seconds = seconds_since(epoch_start);
      const double rate = train_seconds > 0 ? static_cast<double>(steps) / train_seconds : 0.0;
      row[layout.timing] = epoch_seconds;
      row[layout.timing + 1] = rate;
      timing.seconds += epoch_seconds;
      outcome.metrics.append(std::move(row));
      outcome.metrics.write(ctx.folder, plan.metrics_file);
      if (evaluated && stop == RunStatus::Completed) last_evaluated_row = static_cast<std::ptrdiff_t>(outcome.metrics.size()) - 1;
      ctx.log.info(epoch_line(phase, phase_epoch, epoch, outcome.metrics, layout, epoch_seconds, rate));

      if (stop != RunStatus::Completed) {
        outcome.status = stop;
        outcome.message = why;
        ctx.log.warn(why);
        ctx.summary.stop(stop, why);
        break;
      }
      ++outcome.epochs_done;
    }
  }
  ctx.progress.finish();
  outcome.seconds = seconds_since(run_start);
  record_results(outcome.metrics, layout, last_evaluated_row, plan.summary_prefix, ctx.summary);
  ctx.summary.final_metrics[plan.summary_prefix + "epochs_completed"] = outcome.epochs_done;
  merge_certificates(certificates, ctx.summary);
  return outcome;
}

void run_supervised_task(RunContext& ctx) {
  const config::Experiment& experiment = ctx.experiment;
  auto dataset = build_plugin<Dataset>(experiment.dataset, ctx.registry, ctx.host, ctx.summary);
  const DatasetInfo info = dataset->info();
  ctx.summary.dataset_description = info.description;
  ctx.log.info("dataset {}: {}", experiment.dataset.plugin, info.description);
  auto learner = build_plugin<Learner>(experiment.learner, ctx.registry, ctx.host, ctx.summary);
  check_learner_memory(*learner, problem_shape(info), experiment.learner, true);
  learner->setup(problem_shape(info), experiment.seed);
  ctx.log.info("learner {} set up for input {}, target {}, regressor {}, {} classes, seed {}",
               experiment.learner.plugin, info.input_dim, info.target_dim, info.regressor_dim, info.num_classes,
               experiment.seed);

  // Headline: how well each output does on held-out data (train data if there is no test split).
  const char* split = dataset->size(Split::Test) > 0 ? "test_" : "train_";
  for (const std::string& output : learner->output_names())
    ctx.summary.headline.push_back(fmt::format("{}{}{}", split, info.num_classes > 0 ? "acc_" : "mse_", output));
  const TrainingOutcome outcome = train_supervised(ctx, *learner, *dataset, TrainingPlan::from_experiment(experiment));
  if (outcome.status == RunStatus::Diverged) return;  // NaN weights are not worth keeping
  std::ostringstream weights;
  learner->save(weights);
  if (!weights.str().empty()) ctx.folder.write_file_atomic("weights.txt", weights.str());
}

}  // namespace colearn::host::run
