// Data collection around C1 (SPEC.md 6, paper: "training data were manually collected
// around circle C1"): the plant follows C1 with its TRUE Jacobian (plant.kinematics, eq.
// 44 with J in place of J_hat) plus a smooth seeded random joint velocity, so the log
// covers a band of joint space around the circle rather than one curve.
#pragma once

#include <atomic>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colearn/plant.hpp"
#include "host/tasks/control/control_config.hpp"
#include "host/tasks/control/trajectory.hpp"

namespace colearn::host::control {

/// Column names of a robot log with r joints: t, q0.., q_dot0.., x0..x2, x_dot0..x_dot2.
/// Row k holds q_k and x_k at the start of period k and q_dot_k, x_dot_k over it, so that
/// x_dot_k ~ J(q_k) q_dot_k (eq. 41). This is what the `robot_log` dataset reads.
std::vector<std::string> robot_log_columns(Eigen::Index joints);

struct CollectSetup {
  Circle circle;
  Eigen::VectorXd q_start;  // active joints, on x_d(0)
  CollectConfig config;
  double feedback_gain = 2.0;
  double damping = 0.01;
  std::uint64_t seed = 1;  // plant noise and perturbation
};

struct CollectedLog {
  std::vector<std::string> columns;
  Eigen::MatrixXd rows;  // (steps x columns)
  bool interrupted = false;
};

/// The perturbation added to the command: per joint, a first-order low-pass of uniform
/// noise, p_{k+1} = b p_k + sqrt(1 - b^2) sqrt(3) sigma u_k with b = exp(-dt / tau) and
/// u_k uniform in [-1, 1) from the top 53 bits of mt19937_64 (portable). Its stationary
/// std is sigma; it starts at 0.
class SmoothPerturbation {
 public:
  SmoothPerturbation(Eigen::Index joints, double sigma, double time_constant, double dt, std::uint64_t seed);
  /// The current value (r) and one step ahead.
  const Eigen::VectorXd& value() const { return value_; }
  void advance();

 private:
  std::mt19937_64 engine_;
  Eigen::VectorXd value_;
  double keep_ = 0.0, scale_ = 0.0;
};

/// Runs the collection for config.duration seconds. Allocates only before the loop.
CollectedLog collect_around_circle(Plant& plant, const CollectSetup& setup, const std::atomic<bool>* interrupted);

}  // namespace colearn::host::control
