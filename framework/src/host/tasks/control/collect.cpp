#include "host/tasks/control/collect.hpp"

#include <cmath>

#include <fmt/format.h>

#include "colearn/random.hpp"
#include "colearn/robot_log.hpp"
#include "host/run/state/resumable_loop.hpp"

namespace colearn::host::control {

SmoothPerturbation::SmoothPerturbation(Eigen::Index joints, double sigma, double time_constant, double dt,
                                       std::uint64_t seed)
    : engine_(mix_seed(seed)), value_(Eigen::VectorXd::Zero(joints)) {
  keep_ = std::exp(-dt / time_constant);
  scale_ = std::sqrt(1.0 - keep_ * keep_) * std::sqrt(3.0) * sigma;
}

void SmoothPerturbation::save(CheckpointWriter& out, const std::string& prefix) const {
  out.put_random_engine(prefix + ".engine", engine_);
  out.put_matrix(prefix + ".value", value_);
}

void SmoothPerturbation::load(const CheckpointReader& in, const std::string& prefix) {
  in.get_random_engine(prefix + ".engine", engine_);
  in.get_matrix(prefix + ".value", value_);
}

bool has_collect_state(const CheckpointReader& in) { return in.has("control.collect.step"); }

void SmoothPerturbation::advance() {
  for (Eigen::Index j = 0; j < value_.size(); ++j) {
    const double u = uniform_symmetric(engine_);  // [-1, 1)
    value_(j) = keep_ * value_(j) + scale_ * u;
  }
}

CollectedLog collect(Plant& plant, Controller& controller, const Trajectory& trajectory, const CollectSetup& setup,
                     const std::atomic<bool>* interrupted, const LoopCheckpoints& checkpoints) {
  const PlantInfo info = plant.info();
  const Eigen::Index r = info.joints;
  const double dt = info.sample_period;
  const Eigen::Index steps = static_cast<Eigen::Index>(std::llround(setup.config.duration / dt));

  CollectedLog log;
  log.columns = robot_log::columns(static_cast<std::size_t>(r));
  log.rows.setZero(steps, static_cast<Eigen::Index>(log.columns.size()));
  PlantMeasurement now(info), next(info);
  Eigen::VectorXd x_model(3), q_dot_cmd(r);
  Eigen::MatrixXd jacobian(3, r);
  Eigen::Vector3d x, x_d, x_dot_d;
  SmoothPerturbation perturbation(r, setup.config.perturbation, setup.config.perturbation_time_constant, dt,
                                  setup.seed);

  controller.reset();
  plant.reset(setup.q_start, setup.seed);
  Eigen::Index k = 0;
  if (checkpoints.resume && has_collect_state(*checkpoints.resume)) {
    const CheckpointReader& in = *checkpoints.resume;
    if (in.get_int("control.collect.steps") != steps)
      in.fail(fmt::format("written for a collection of {} periods; this run collects {}",
                          in.get_int("control.collect.steps"), steps));
    k = load_rows(in, "control.collect.rows", log.rows);
    if (in.get_int("control.collect.step") != k) in.fail("damaged collection records (step and rows disagree)");
    perturbation.load(in, "control.collect.perturbation");
    load_plant(in, plant);
    load_controller(in, controller);
  }
  plant.measure(now);  // the measurement after the last period: a function of the plant's state
  // The carry at the start of period k: what a checkpoint written there holds.
  run::ResumableLoop resumable(checkpoints.checkpoints, [&](CheckpointWriter& out) {
    out.put_int("control.collect.steps", steps);
    out.put_int("control.collect.step", k);
    save_rows(out, "control.collect.rows", log.rows, k);
    perturbation.save(out, "control.collect.perturbation");
    save_plant(out, plant);
    save_controller(out, controller);
  });
  for (; k < steps; ++k) {
    if (!resumable.proceed(static_cast<std::uint64_t>(k), interrupted && interrupted->load(std::memory_order_relaxed))) {
      log.interrupted = true;
      break;
    }
    const double t = static_cast<double>(k) * dt;
    trajectory.at(t, x_d, x_dot_d);
    x = now.x;
    // The true model at the measured (noisy) angles: what a controller with a perfect
    // kinematic model but real sensors would command.
    plant.kinematics(now.q, x_model, jacobian);
    controller.command(ControlInput(t, now.q, x, x_d, x_dot_d, jacobian), q_dot_cmd);
    q_dot_cmd += perturbation.value();
    perturbation.advance();
    plant.apply(q_dot_cmd);
    plant.measure(next);

    auto row = log.rows.row(k);
    row(0) = t;
    row.segment(robot_log::q_column(), r) = now.q.transpose();
    row.segment(robot_log::q_dot_column(r), r) = next.q_dot.transpose();
    row.segment(robot_log::x_column(r), 3) = now.x.transpose();
    row.segment(robot_log::x_dot_column(r), 3) = next.x_dot.transpose();
    std::swap(now, next);
  }
  log.rows.conservativeResize(k, Eigen::NoChange);
  return log;
}

}  // namespace colearn::host::control
