#include "host/tasks/control/collect.hpp"

#include <cmath>

#include <fmt/format.h>

#include "host/tasks/control/tracking.hpp"
#include "colearn/random.hpp"

namespace colearn::host::control {

std::vector<std::string> robot_log_columns(Eigen::Index joints) {
  std::vector<std::string> columns{"t"};
  for (Eigen::Index j = 0; j < joints; ++j) columns.push_back(fmt::format("q{}", j));
  for (Eigen::Index j = 0; j < joints; ++j) columns.push_back(fmt::format("q_dot{}", j));
  for (int i = 0; i < 3; ++i) columns.push_back(fmt::format("x{}", i));
  for (int i = 0; i < 3; ++i) columns.push_back(fmt::format("x_dot{}", i));
  return columns;
}

SmoothPerturbation::SmoothPerturbation(Eigen::Index joints, double sigma, double time_constant, double dt,
                                       std::uint64_t seed)
    : engine_(mix_seed(seed)), value_(Eigen::VectorXd::Zero(joints)) {
  keep_ = std::exp(-dt / time_constant);
  scale_ = std::sqrt(1.0 - keep_ * keep_) * std::sqrt(3.0) * sigma;
}

void SmoothPerturbation::advance() {
  for (Eigen::Index j = 0; j < value_.size(); ++j) {
    const double u = uniform_symmetric(engine_);  // [-1, 1)
    value_(j) = keep_ * value_(j) + scale_ * u;
  }
}

CollectedLog collect_around_circle(Plant& plant, const CollectSetup& setup, const std::atomic<bool>* interrupted) {
  const PlantInfo info = plant.info();
  const Eigen::Index r = info.joints;
  const double dt = info.sample_period;
  const Eigen::Index steps = static_cast<Eigen::Index>(std::llround(setup.config.duration / dt));

  CollectedLog log;
  log.columns = robot_log_columns(r);
  log.rows.setZero(steps, static_cast<Eigen::Index>(log.columns.size()));
  PlantMeasurement now(info), next(info);
  Eigen::VectorXd x_model(3), q_dot_cmd(r);
  Eigen::MatrixXd jacobian(3, r);
  Eigen::Vector3d x, x_d, x_dot_d;
  DampedPseudoInverse inverse(setup.damping);
  SmoothPerturbation perturbation(r, setup.config.perturbation, setup.config.perturbation_time_constant, dt,
                                  setup.seed);

  plant.reset(setup.q_start, setup.seed);
  plant.measure(now);
  Eigen::Index k = 0;
  for (; k < steps; ++k) {
    if (interrupted && interrupted->load(std::memory_order_relaxed)) {
      log.interrupted = true;
      break;
    }
    const double t = static_cast<double>(k) * dt;
    setup.circle.at(t, x_d, x_dot_d);
    x = now.x;
    // The true model at the measured (noisy) angles: what a controller with a perfect
    // kinematic model but real sensors would command.
    plant.kinematics(now.q, x_model, jacobian);
    inverse.solve(jacobian, reference_velocity(x, x_d, x_dot_d, setup.feedback_gain), q_dot_cmd);
    q_dot_cmd += perturbation.value();
    perturbation.advance();
    plant.apply(q_dot_cmd);
    plant.measure(next);

    auto row = log.rows.row(k);
    row(0) = t;
    row.segment(1, r) = now.q.transpose();
    row.segment(1 + r, r) = next.q_dot.transpose();
    row.segment(1 + 2 * r, 3) = now.x.transpose();
    row.segment(4 + 2 * r, 3) = next.x_dot.transpose();
    std::swap(now, next);
  }
  log.rows.conservativeResize(k, Eigen::NoChange);
  return log;
}

}  // namespace colearn::host::control
