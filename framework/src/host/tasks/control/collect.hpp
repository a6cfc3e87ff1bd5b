// Data collection along the reference (SPEC.md 6, paper: "training data were manually
// collected around circle C1"): the controller plugin follows the trajectory plugin with
// the plant's TRUE Jacobian (plant.kinematics, eq. 44 with J in place of J_hat) plus a
// smooth seeded random joint velocity (the excitation, a setting of the control task:
// control.collect.perturbation*), so the log covers a band of joint space around the
// path rather than one curve. The log's columns are the robot-log contract
// (colearn/robot_log.hpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colearn/controller.hpp"
#include "colearn/plant.hpp"
#include "colearn/trajectory.hpp"
#include "colearn/checkpoint.hpp"
#include "host/tasks/control/control_config.hpp"
#include "host/tasks/control/control_state.hpp"

namespace colearn::host::control {

struct CollectSetup {
  Eigen::VectorXd q_start;  // active joints, on x_d(0)
  CollectConfig config;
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
  /// Its engine and value as records "<prefix>.engine" and "<prefix>.value", exactly.
  void save(CheckpointWriter& out, const std::string& prefix) const;
  void load(const CheckpointReader& in, const std::string& prefix);

 private:
  std::mt19937_64 engine_;
  Eigen::VectorXd value_;
  double keep_ = 0.0, scale_ = 0.0;
};

/// Runs the collection for config.duration seconds. Allocates only before the loop (and
/// when it writes a checkpoint). With `checkpoints`: its carry (records "control.collect.*":
/// the period, the rows so far, the perturbation's stream and value, the plant's and the
/// controller's states) goes into every run checkpoint written while it runs, which it
/// writes when due and when interrupted; a `checkpoints.resume` with those records
/// continues from its period, bit for bit.
CollectedLog collect(Plant& plant, Controller& controller, const Trajectory& trajectory, const CollectSetup& setup,
                     const std::atomic<bool>* interrupted, const LoopCheckpoints& checkpoints = {});

/// Whether `in` holds a collection in progress.
bool has_collect_state(const CheckpointReader& in);

}  // namespace colearn::host::control
