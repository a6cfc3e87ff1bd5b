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

/// What the gain rule is told about one output at one step.
struct GainInputs {
  double l0 = 0.0;           // the phase's starting gain
  double kappa = 0.0;        // the phase's safety factor in (0, 1)
  bool bounded = true;       // false with `norm: off`: L = l0, unbounded
  double slope_bound = 0.0;  // f_phiM of the output's activation
  /// alpha * d(k) of this output (>= 0). With `norm: off` it is still computed with the
  /// spectral bound, so the margin reports the true condition and a user sees it fail.
  double alpha_d = 0.0;
};

/// L(k) = min(l0, kappa * 2 / (f_phiM * alpha_d)) when `bounded`, else l0, and the
/// margin of the paper's condition for that L.
GainDecision decide_gain(const GainInputs& in);

/// Upper bound on lambda_max(G) = ||M||_2^2 for a symmetric positive semi-definite
/// G = M M^T (k x k): lambda_max <= tr(G^q)^(1/q) with q = 2^squarings, since
/// tr(G^q) = sum_i lambda_i^q. Never below the true value (up to rounding in double,
/// far below the margin the learner adds); at most rank(G)^(1/q) times above it.
/// Repeated squaring with trace normalisation keeps every entry in [0, 1].
/// `work` must be a k x k scratch matrix (no allocation happens here).
double spectral_norm_sq_upper_bound(const Eigen::Ref<const Eigen::MatrixXd>& gram, int squarings,
                                    Eigen::Ref<Eigen::MatrixXd> work_a, Eigen::Ref<Eigen::MatrixXd> work_b);

}  // namespace colearn::collaborative
