// colearn SDK: the resolved-rate law of the paper's eq. 44 with a damped least-squares
// inverse, for controllers that build on it (the in-tree resolved_rate and
// saturated_resolved_rate; an out-of-tree variant). Header-only; allocates nothing after
// construction.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace colearn {

/// The damped least-squares inverse of a 3 x r Jacobian (Nakamura & Hanafusa; Wampler):
///     q_dot = J^T (J J^T + lambda^2 I_3)^{-1} v,
/// i.e. the SVD pseudo-inverse with each singular value s replaced by s / (s^2 + lambda^2):
/// equal to pinv(J) v when s >> lambda, bounded by |v| / (2 lambda) near a singularity.
/// lambda (m) = 0 gives the exact pseudo-inverse for full row rank. Buffers are fixed-size
/// or sized once: solve() allocates nothing.
class DampedPseudoInverse {
 public:
  explicit DampedPseudoInverse(double damping) : damping_squared_(damping * damping) {}
  /// jacobian (3 x r), v (3) -> q_dot (r). Compiled as a function of its own (noipa: never
  /// inlined or specialised into a caller), so that its floating-point operations, and
  /// their contraction into FMAs, are the same in every plugin and the host that use it.
  __attribute__((noipa)) void solve(const Eigen::Ref<const Eigen::MatrixXd>& jacobian, const Eigen::Vector3d& v,
             Eigen::Ref<Eigen::VectorXd> q_dot) {
    gram_.noalias() = jacobian * jacobian.transpose();
    gram_.diagonal().array() += damping_squared_;
    factor_.compute(gram_);
    weights_ = factor_.solve(v);
    q_dot.noalias() = jacobian.transpose() * weights_;
  }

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
