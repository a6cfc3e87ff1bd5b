// colearn SDK: the plant plugin interface (a robot or any system driven by velocity
// commands in closed loop). The host's control loop owns time; the plant owns its
// model, its sensors' noise and the latency and limits of its actuators.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colearn/export.hpp"

namespace colearn {

struct PlantInfo {
  Eigen::Index joints = 0;     // r: active joints, the size of q and q_dot the host sees
  Eigen::Index task_dim = 0;   // size of x (3: end-effector position)
  double sample_period = 0.0;  // s
  std::vector<std::string> joint_names;  // active joints, size r
  /// Whole periods between apply(q_dot_cmd) and the period in which that command acts
  /// (0: it acts over the very next period). Closed-loop learners size their gains by it.
  int command_latency_steps = 0;
};

/// What the plant's sensors report at the current step (noise included).
struct PlantMeasurement {
  Eigen::VectorXd q;      // active joint angles, rad (r)
  Eigen::VectorXd q_dot;  // joint velocities actually applied over the last period, rad/s (r)
  Eigen::VectorXd x;      // task-space position, m (task_dim)
  Eigen::VectorXd x_dot;  // task-space velocity over the last period, m/s (task_dim)

  PlantMeasurement() = default;
  /// Sized for `info`, zeroed: what Plant::measure() writes into.
  explicit PlantMeasurement(const PlantInfo& info)
      : q(Eigen::VectorXd::Zero(info.joints)),
        q_dot(Eigen::VectorXd::Zero(info.joints)),
        x(Eigen::VectorXd::Zero(info.task_dim)),
        x_dot(Eigen::VectorXd::Zero(info.task_dim)) {}
};

class COLEARN_EXPORT Plant {
 public:
  virtual ~Plant() = default;

  virtual PlantInfo info() const = 0;

  /// Puts the plant at active joint angles q0 (size r) at rest; reseeds its noise.
  virtual void reset(const Eigen::Ref<const Eigen::VectorXd>& q0, std::uint64_t seed) = 0;

  /// Sends a joint-velocity command (size r) and advances one sample period. Latency,
  /// velocity limits and joint limits are applied inside, as the real arm would.
  virtual void apply(const Eigen::Ref<const Eigen::VectorXd>& q_dot_cmd) = 0;

  /// The measurement after the last apply() (or at reset). `m`'s vectors are sized by the
  /// caller from info(); the plant only writes into them.
  virtual void measure(PlantMeasurement& m) const = 0;

  /// The noise-free model at active joint angles q: task position x (task_dim) and its
  /// Jacobian J = dx/dq (task_dim x r). The ground truth for data collection and tests.
  virtual void kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> x,
                          Eigen::Ref<Eigen::MatrixXd> jacobian) const = 0;
};

}  // namespace colearn
