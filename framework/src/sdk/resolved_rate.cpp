// The damped least-squares inverse of colearn/resolved_rate.hpp, compiled here once for
// every user of the SDK (see the header for why).
#include "colearn/resolved_rate.hpp"

namespace colearn {

void DampedPseudoInverse::solve(const Eigen::Ref<const Eigen::MatrixXd>& jacobian, const Eigen::Vector3d& v,
                                Eigen::Ref<Eigen::VectorXd> q_dot) {
  // The two products as plain sums in column order. Eigen's `J * J^T` into a 3 x 3 sums in
  // another order where the destination happens to be aligned to 16 bytes (a packet path)
  // than where it is not, so the same call gave numbers one rounding apart depending on
  // where the object lived in memory.
  const Eigen::Index r = jacobian.cols();
  for (Eigen::Index a = 0; a < 3; ++a)
    for (Eigen::Index b = 0; b <= a; ++b) {
      double sum = 0.0;
      for (Eigen::Index k = 0; k < r; ++k) sum += jacobian(a, k) * jacobian(b, k);
      gram_(a, b) = sum;
      gram_(b, a) = sum;
    }
  gram_.diagonal().array() += damping_squared_;
  factor_.compute(gram_);
  weights_ = factor_.solve(v);
  for (Eigen::Index k = 0; k < r; ++k)
    q_dot[k] = jacobian(0, k) * weights_[0] + jacobian(1, k) * weights_[1] + jacobian(2, k) * weights_[2];
}

}  // namespace colearn
