// task: control — (i) data collection around C1 with the true Jacobian, (ii) offline
// training of the learner on that log (the runner's supervised loop: pretrain, finetune),
// (iii) closed-loop tracking of C1 per mode (frozen, online), (iv) tracking and
// chattering measures into summary.json, tracking CSVs and plots. docs/robot.md.
#include "host/tasks/control/control_task.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "host/engine/memory_check.hpp"
#include "host/tasks/control/chattering.hpp"
#include "host/tasks/control/collect.hpp"
#include "host/tasks/control/control_config.hpp"
#include "host/tasks/control/tracking.hpp"
#include "host/run/plots/plots.hpp"
#include "host/run/plugins/plugin_build.hpp"
#include "host/run/plots/metric_plots.hpp"
#include "host/run/training/training_loop.hpp"

namespace colearn::host::control {

namespace {

using run::RunContext;
using run::RunStatus;

nlohmann::json to_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

/// Mean and population std of the training rows' joint angles: the same statistics the
/// robot_log dataset computes, handed to it explicitly so training and the closed loop
/// normalise identically by construction.
InputNormaliser training_normaliser(const CollectedLog& log, Eigen::Index joints, double test_fraction) {
  const Eigen::Index n = log.rows.rows();
  const Eigen::Index train = n - static_cast<Eigen::Index>(std::floor(test_fraction * static_cast<double>(n)));
  const auto q = log.rows.topRows(train).middleCols(1, joints);
  InputNormaliser out;
  out.mean = q.colwise().mean().transpose();
  out.std = ((q.rowwise() - out.mean.transpose()).array().square().colwise().sum() / static_cast<double>(train))
                .sqrt()
                .transpose();
  for (Eigen::Index j = 0; j < joints; ++j)
    if (!(out.std(j) > 1e-12)) out.std(j) = 1.0;
  return out;
}

std::vector<double> to_std_vector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

void plot_tracking(RunContext& ctx, const std::string& mode, const std::string& csv, Eigen::Index joints) {
  run::PlotRequest error;
  error.csv = csv;
  error.x_column = "t";
  error.series = {{"error_norm", "||x - x_d||", false}};
  error.title = fmt::format("tracking error, {} weights", mode);
  error.x_label = "t (s)";
  error.y_label = "m";
  error.png = fmt::format("plots/tracking_error_{}.png", mode);
  run::PlotRequest command = error;
  command.series.clear();
  for (Eigen::Index j = 0; j < joints; ++j)
    command.series.push_back({fmt::format("q_dot_cmd{}", j), fmt::format("q_dot_cmd{}", j), false});
  command.title = fmt::format("reference input q_dot_cmd (eq. 44), {} weights", mode);
  command.y_label = "rad/s";
  command.png = fmt::format("plots/q_dot_cmd_{}.png", mode);
  for (const run::PlotRequest* request : {&error, &command}) {
    const std::string problem = run::plot_csv_columns(ctx.folder, *request);
    if (!problem.empty()) {
      ctx.log.warn("plots: {}", problem);
      ctx.summary.warnings.push_back("plots: " + problem);
      if (!run::gnuplot_available()) return;  // one warning is enough
    }
  }
}

}  // namespace

void run_control_task(RunContext& ctx) {
  using Clock = std::chrono::steady_clock;
  const config::Experiment& experiment = ctx.experiment;
  if (!experiment.plant)
    throw config::LocatedError(experiment.resolved.where, "task: control needs a 'plant:' section");

  // The plant and the control section (validated against the plant's joint count).
  PluginPtr<Plant> plant = run::build_plugin<Plant>(*experiment.plant, ctx.registry, ctx.host, ctx.summary);
  const PlantInfo info = plant->info();
  const Eigen::Index r = info.joints;
  if (info.task_dim != 3)
    throw Error(fmt::format("task: control tracks a 3-d position; plant '{}' has task_dim {}", experiment.plant->plugin,
                            info.task_dim));
  const ControlConfig cfg = parse_control(experiment.control, r);
  const double dt = info.sample_period;
  if (!(cfg.measures.cutoff_hz < 0.5 / dt)) {
    const config::Node* at = experiment.control.find_path("measures.cutoff_hz");
    throw config::LocatedError(at ? at->where : experiment.control.where,
                               fmt::format("control.measures.cutoff_hz: expected below the Nyquist frequency {} Hz of "
                                           "the plant's sample period {} s, got {}",
                                           0.5 / dt, dt, cfg.measures.cutoff_hz));
  }

  // C1 and the start pose on it.
  Circle circle;
  circle.radius = cfg.trajectory.radius;
  circle.period = cfg.trajectory.period;
  circle.plane = cfg.trajectory.plane;
  if (cfg.trajectory.centre) {
    circle.centre = *cfg.trajectory.centre;
  } else {
    Eigen::VectorXd x(3);
    Eigen::MatrixXd jacobian(3, r);
    plant->kinematics(*cfg.trajectory.centre_from_q, x, jacobian);
    circle.centre = Eigen::Vector3d(x(0), x(1), x(2));
  }
  Eigen::Vector3d x_start, v_start;
  circle.at(0.0, x_start, v_start);
  const Eigen::VectorXd guess = cfg.trajectory.ik_guess_q ? *cfg.trajectory.ik_guess_q : *cfg.trajectory.centre_from_q;
  const Eigen::VectorXd q_start = inverse_kinematics(*plant, x_start, guess);
  ctx.log.info("C1: centre ({:.4f}, {:.4f}, {:.4f}) m, radius {} m, period {} s, plane {}; start q = [{}]",
               circle.centre(0), circle.centre(1), circle.centre(2), circle.radius, circle.period,
               to_string(circle.plane), fmt::join(to_std_vector(q_start), ", "));

  // (i) Collection.
  auto started = Clock::now();
  CollectSetup collect;
  collect.circle = circle;
  collect.q_start = q_start;
  collect.config = cfg.collect;
  collect.feedback_gain = cfg.feedback_gain;
  collect.damping = cfg.damping;
  collect.seed = ctx.seed();
  const CollectedLog log = collect_around_circle(*plant, collect, &ctx.interrupted);
  ctx.folder.write_file_atomic(cfg.collect.log, to_csv(log.columns, log.rows));
  ctx.summary.phase_timings["collect"] = {std::chrono::duration<double>(Clock::now() - started).count(),
                                          static_cast<std::uint64_t>(log.rows.rows())};
  ctx.log.info("collected {} samples ({} s) into {}", log.rows.rows(), cfg.collect.duration, cfg.collect.log);
  if (log.interrupted) {
    ctx.summary.stop(RunStatus::Interrupted, "interrupted during data collection");
    return;
  }

  // (ii) Offline training on the log, through the robot_log dataset.
  const InputNormaliser normaliser = training_normaliser(log, r, cfg.collect.test_fraction);
  const PluginRecord& dataset_record = ctx.registry.require(PluginKind::Dataset, "robot_log");
  ctx.summary.plugins_used["dataset"] = &dataset_record;
  const Params dataset_params = make_params(dataset_record.params, {{"file", ctx.folder.file(cfg.collect.log)},
                                                                    {"test_fraction", cfg.collect.test_fraction},
                                                                    {"input_mean", to_std_vector(normaliser.mean)},
                                                                    {"input_std", to_std_vector(normaliser.std)}});
  const PluginPtr<Dataset> dataset = ctx.registry.create<Dataset>(dataset_record, dataset_params, ctx.host);
  ctx.summary.dataset_description = dataset->info().description;

  PluginPtr<Learner> learner = run::build_plugin<Learner>(experiment.learner, ctx.registry, ctx.host, ctx.summary);
  ProblemShape shape = run::problem_shape(dataset->info());
  shape.loop_delay_steps = info.command_latency_steps;  // the closed loop's delay, for online gains
  run::check_learner_memory(*learner, shape, experiment.learner, true);
  learner->setup(shape, ctx.seed());
  bool wants_online = false;
  for (TrackMode m : cfg.track.modes) wants_online = wants_online || m == TrackMode::Online;
  if (wants_online) {
    const auto phases = learner->phases();
    if (std::find(phases.begin(), phases.end(), "online") == phases.end())
      throw config::LocatedError(experiment.learner.where,
                                 fmt::format("control.track.modes has online, but learner '{}' has no phase 'online' "
                                             "(its phases: {})",
                                             experiment.learner.plugin, fmt::join(phases, ", ")));
  }
  run::TrainingPlan plan = run::TrainingPlan::from_experiment(experiment);
  plan.metrics_file = "offline_metrics.csv";
  plan.summary_prefix = "offline_";
  const run::TrainingOutcome outcome = run::train_supervised(ctx, *learner, *dataset, plan);
  if (outcome.status != RunStatus::Completed) return;  // diverged or interrupted: summary.stop() was called

  // (iii) Tracking. Frozen never updates the weights, so it runs first and the online
  // mode starts from exactly the same offline weights in the same learner.
  std::vector<TrackMode> order;
  for (TrackMode m : {TrackMode::Frozen, TrackMode::Online})
    if (std::find(cfg.track.modes.begin(), cfg.track.modes.end(), m) != cfg.track.modes.end()) order.push_back(m);
  nlohmann::json modes_json = nlohmann::json::object();
  std::map<TrackMode, double> rms_by_mode;
  const Eigen::Index skip = static_cast<Eigen::Index>(std::llround(cfg.measures.skip / dt));
  for (TrackMode mode : order) {
    const std::string name = to_string(mode);
    if (mode == TrackMode::Online) learner->begin_phase("online");
    TrackingSetup setup;
    setup.circle = circle;
    setup.q_start = q_start;
    setup.duration = cfg.track.duration;
    setup.feedback_gain = cfg.feedback_gain;
    setup.damping = cfg.damping;
    setup.mode = mode;
    setup.learning_signal = cfg.track.learning_signal;
    setup.seed = ctx.seed() + 1;  // a noise stream other than the collection's
    started = Clock::now();
    const TrackingRecord record = track_circle(*plant, *learner, normaliser, setup, &ctx.interrupted);
    const std::string csv = fmt::format("tracking_{}.csv", name);
    ctx.folder.write_file_atomic(csv, to_csv(record.columns, record.rows));
    ctx.summary.phase_timings["tracking_" + name] = {std::chrono::duration<double>(Clock::now() - started).count(),
                                                    static_cast<std::uint64_t>(record.steps_done)};
    for (const run::CertificateRecord& c : record.certificates) {
      run::CertificateRecord keyed = c;
      keyed.name = "online_" + c.name;
      ctx.summary.convergence[keyed.name] = keyed;
    }
    if (cfg.plots && experiment.output.plots) plot_tracking(ctx, name, csv, r);

    const Eigen::Index used = record.steps_done - skip;
    if (used >= 3) {
      const TrackingMeasures tracking = tracking_measures(record.rows.col(record.error_norm_column).tail(used));
      const ChatteringMeasures chatter =
          chattering_measures(record.rows.block(skip, record.first_command_column, used, r), dt, cfg.measures.cutoff_hz);
      auto& final = ctx.summary.final_metrics;
      final[name + "_rms_error"] = tracking.rms_error;
      final[name + "_max_error"] = tracking.max_error;
      final[name + "_chatter_d2"] = chatter.d2;
      final[name + "_chatter_hf"] = chatter.hf;
      for (Eigen::Index j = 0; j < r; ++j) {
        final[fmt::format("{}_chatter_d2_q{}", name, j)] = chatter.d2_per_joint(j);
        final[fmt::format("{}_chatter_hf_q{}", name, j)] = chatter.hf_per_joint(j);
      }
      rms_by_mode[mode] = tracking.rms_error;
      for (const char* measure : {"_rms_error", "_chatter_d2", "_chatter_hf"})
        ctx.summary.headline.push_back(name + measure);
      modes_json[name] = {{"steps", record.steps_done},
                          {"rms_error", tracking.rms_error},
                          {"max_error", tracking.max_error},
                          {"chatter_d2", chatter.d2},
                          {"chatter_hf", chatter.hf},
                          {"csv", csv}};
      ctx.log.info("{} tracking: rms error {:.3g} m, max {:.3g} m, chatter d2 {:.3g} rad/s/step, hf share {:.3g}", name,
                   tracking.rms_error, tracking.max_error, chatter.d2, chatter.hf);
    }
    if (record.interrupted) {
      ctx.summary.stop(RunStatus::Interrupted, record.message);
      break;
    }
    if (record.diverged) {
      ctx.summary.stop(RunStatus::Diverged, record.message);
      break;
    }
  }
  if (rms_by_mode.count(TrackMode::Frozen) && rms_by_mode.count(TrackMode::Online) && rms_by_mode[TrackMode::Frozen] > 0)
    ctx.summary.final_metrics["online_over_frozen_rms"] = rms_by_mode[TrackMode::Online] / rms_by_mode[TrackMode::Frozen];

  ctx.summary.extra["control"] = {
      {"plant", {{"joints", info.joint_names}, {"sample_period", dt}}},
      {"circle",
       {{"centre", to_json(circle.centre)},
        {"radius", circle.radius},
        {"period", circle.period},
        {"plane", to_string(circle.plane)}}},
      {"q_start", to_json(q_start)},
      {"feedback_gain", cfg.feedback_gain},
      {"damping", cfg.damping},
      {"learning_signal", to_string(cfg.track.learning_signal)},
      {"input_mean", to_json(normaliser.mean)},
      {"input_std", to_json(normaliser.std)},
      {"collected_samples", log.rows.rows()},
      {"measures", {{"cutoff_hz", cfg.measures.cutoff_hz}, {"skip_s", cfg.measures.skip}}},
      {"modes", modes_json}};

  if (experiment.output.plots) {
    for (const std::string& problem : run::plot_metrics(ctx.folder, "offline_metrics.csv")) {
      ctx.log.warn("plots: {}", problem);
      ctx.summary.warnings.push_back("plots: " + problem);
    }
  }
}

}  // namespace colearn::host::control
