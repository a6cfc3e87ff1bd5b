// Kinematic control of the plant along C1 (paper eq. 44) with a true or learned Jacobian,
// and the closed-loop tracking run with frozen or online-updated weights (eq. 47).
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Dense>

#include "colearn/learner.hpp"
#include "colearn/plant.hpp"
#include "host/tasks/control/control_config.hpp"
#include "host/tasks/control/trajectory.hpp"
#include "host/run/files/metrics_table.hpp"

namespace colearn::host::control {

/// The damped least-squares inverse of a 3 x r Jacobian (Nakamura & Hanafusa; Wampler):
///     q_dot = J^T (J J^T + lambda^2 I_3)^{-1} v,
/// i.e. the SVD pseudo-inverse with each singular value s replaced by s / (s^2 + lambda^2):
/// equal to pinv(J) v when s >> lambda, bounded by |v| / (2 lambda) near a singularity.
/// lambda (m) = 0 gives the exact pseudo-inverse for full row rank. Buffers are fixed-size
/// or sized once: solve() allocates nothing.
class DampedPseudoInverse {
 public:
  explicit DampedPseudoInverse(double damping) : damping_squared_(damping * damping) {}
  /// jacobian (3 x r), v (3) -> q_dot (r).
  void solve(const Eigen::Ref<const Eigen::MatrixXd>& jacobian, const Eigen::Vector3d& v,
             Eigen::Ref<Eigen::VectorXd> q_dot);

 private:
  double damping_squared_;
  Eigen::Matrix3d gram_;
  Eigen::LDLT<Eigen::Matrix3d> factor_;
  Eigen::Vector3d weights_;
};

/// Eq. 44's task-space reference: v = x_dot_d - a (x - x_d).
inline Eigen::Vector3d reference_velocity(const Eigen::Vector3d& x, const Eigen::Vector3d& x_d,
                                          const Eigen::Vector3d& x_dot_d, double gain) {
  return x_dot_d - gain * (x - x_d);
}

/// Active joint angles (r) whose true FK is `target`, by damped Newton steps on
/// plant.kinematics from `guess`. Throws colearn::Error if it does not converge to 1e-9 m
/// (target out of reach, or a singular start).
Eigen::VectorXd inverse_kinematics(const Plant& plant, const Eigen::Vector3d& target, const Eigen::VectorXd& guess);

/// Input normalisation of the learner: input = (q - mean) / std, per active joint.
struct InputNormaliser {
  Eigen::VectorXd mean, std;
  void apply(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> input) const {
    input = ((q - mean).array() / std.array()).matrix();
  }
};

/// One tracking run's per-step table and how it ended.
struct TrackingRecord {
  std::vector<std::string> columns;  // t, x0..2, x_d0..2, error0..2, error_norm, q_dot_cmd0.., then diagnostics
  Eigen::MatrixXd rows;              // (steps_done x columns)
  Eigen::Index first_command_column = 0;
  Eigen::Index error_norm_column = 0;
  Eigen::Index steps_done = 0;
  bool diverged = false;
  bool interrupted = false;
  std::string message;  // why it stopped early
  /// Online: one record per certificate diagnostic of the learner (margin > 0 each step).
  std::vector<run::CertificateRecord> certificates;
};

struct TrackingSetup {
  Circle circle;
  Eigen::VectorXd q_start;  // active joints, on x_d(0)
  double duration = 30.0;   // s
  double feedback_gain = 2.0;
  double damping = 0.01;
  TrackMode mode = TrackMode::Frozen;
  LearningSignal learning_signal = LearningSignal::Commanded;
  std::uint64_t seed = 1;  // plant noise
};

/// Tracks C1 with J_hat = the learner's control output reshaped 3 x r (eq. 44). Online:
/// after each period, learner.step() with input = normalised q_k, target = measured
/// x_dot over the period, regressor = the learning signal (commanded or measured q_dot),
/// control_error = eps = (x_dot - x_dot_d) + a (x_k - x_d(t_k)) (eq. 47). The caller has
/// called begin_phase("online") for the online mode. Allocates only before the loop.
TrackingRecord track_circle(Plant& plant, Learner& learner, const InputNormaliser& normaliser, const TrackingSetup& setup,
                            const std::atomic<bool>* interrupted);

/// The record as CSV (shortest round-trip numbers).
std::string to_csv(const std::vector<std::string>& columns, const Eigen::Ref<const Eigen::MatrixXd>& rows);

}  // namespace colearn::host::control
