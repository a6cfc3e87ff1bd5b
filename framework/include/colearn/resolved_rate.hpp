// colearn SDK: the resolved-rate law of the paper's eq. 44 with a damped least-squares
// inverse, for controllers that build on it (the in-tree resolved_rate and
// saturated_resolved_rate; an out-of-tree variant). Allocates nothing after construction.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "colearn/export.hpp"

namespace colearn {

/// The damped least-squares inverse of a 3 x r Jacobian (Nakamura & Hanafusa; Wampler):
///     q_dot = J^T (J J^T + lambda^2 I_3)^{-1} v,
/// i.e. the SVD pseudo-inverse with each singular value s replaced by s / (s^2 + lambda^2):
/// equal to pinv(J) v when s >> lambda, bounded by |v| / (2 lambda) near a singularity.
/// lambda (m) = 0 gives the exact pseudo-inverse for full row rank. Buffers are fixed-size
/// or sized once: solve() allocates nothing.
class COLEARN_EXPORT DampedPseudoInverse {
 public:
  explicit DampedPseudoInverse(double damping) : damping_squared_(damping * damping) {}
  /// jacobian (3 x r), v (3) -> q_dot (r). Compiled once, in the SDK library
  /// (framework/src/sdk/resolved_rate.cpp), so that the host, every plugin and a test all
  /// run the same machine code and get the same numbers bit for bit, whatever compiler or
  /// flags built them: an inline copy per translation unit could be optimised differently
  /// (it was, by clang, one rounding apart).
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

}  // namespace colearn
