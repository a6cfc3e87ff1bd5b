// The analytic gain rule of the collaborative learner (SPEC.md section 3, paper eqs. 31,
// 39-40): the pure functions the learner applies per step, kept apart so tests can check
// them on constructed cases.
#pragma once

#include <Eigen/Core>

namespace colearn::collaborative {

/// What the gain rule decided for one output at one step.
struct GainDecision {
  double gain = 0.0;          // L used this step (L = gain * I)
  double bound = 0.0;         // kappa * 2 / (f_phiM * alpha d(k)); +inf when alpha d(k) = 0
  bool bound_active = false;  // the bound cut the gain below l0
  /// The paper's condition 2L/f - alpha d L^2 > 0 written dimensionless:
  /// 1 - f_phiM * alpha d(k) * L / 2. Positive iff Delta V(k) <= 0 is certified.
  double margin = 1.0;
};

/// L(k) = min(l0, kappa * 2 / (f_phiM * alpha_d)) when `bounded`, else l0.
/// `alpha_d` is the product alpha * d(k) the bound uses (>= 0); `alpha_d_margin` the one
/// the reported margin uses (the same unless the bound is off, where the margin still
/// reports the true, spectral-norm condition so a user sees it fail).
GainDecision decide_gain(double l0, double kappa, double slope_bound, double alpha_d, bool bounded,
                         double alpha_d_margin);

/// Upper bound on lambda_max(G) = ||M||_2^2 for a symmetric positive semi-definite
/// G = M M^T (k x k): lambda_max <= tr(G^q)^(1/q) with q = 2^squarings, since
/// tr(G^q) = sum_i lambda_i^q. Never below the true value (up to rounding in double,
/// far below the margin the learner adds); at most rank(G)^(1/q) times above it.
/// Repeated squaring with trace normalisation keeps every entry in [0, 1].
/// `work` must be a k x k scratch matrix (no allocation happens here).
double spectral_norm_sq_upper_bound(const Eigen::Ref<const Eigen::MatrixXd>& gram, int squarings,
                                    Eigen::Ref<Eigen::MatrixXd> work_a, Eigen::Ref<Eigen::MatrixXd> work_b);

}  // namespace colearn::collaborative
