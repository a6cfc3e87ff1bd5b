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
  /// The closed-loop condition q <= q*(d) (docs/delay-aware-gain.md) written the same
  /// way: 1 - q / q*(d) with q = f_phiM alpha d(k) L the normalised loop gain. Equals
  /// `margin` when q*(d) = 2 (no delay).
  double loop_margin = 1.0;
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
  /// The largest stable normalised gain the bound divides by: 2 (the paper's condition),
  /// or q*(d) of the loop's delay when the gain rule is delay-aware.
  double stability_limit = 2.0;
  /// q*(d) of the loop the update acts in (2 without a loop or delay), for loop_margin.
  double loop_limit = 2.0;
};

/// L(k) = min(l0, kappa * stability_limit / (f_phiM * alpha_d)) when `bounded`, else l0,
/// the margin of the paper's condition for that L and its closed-loop margin.
GainDecision decide_gain(const GainInputs& in);

/// q*(d) = 2 cos(d pi / (2d + 1)): x(n+1) - x(n) + q x(n-d) = 0 is asymptotically stable
/// iff 0 < q < q*(d) (Levin and May 1976; Kuruklis 1994). q*(0) = 2 exactly, q*(1) = 1,
/// q*(2) = 0.618..., ~ pi / (2d + 1) for large d.
double delay_stability_limit(int delay_steps);

/// Upper bound on lambda_max(G) = ||M||_2^2 for a symmetric positive semi-definite
/// G = M M^T (k x k): lambda_max <= tr(G^q)^(1/q) with q = 2^squarings, since
/// tr(G^q) = sum_i lambda_i^q. Never below the true value (up to rounding in double,
/// far below the margin the learner adds); at most rank(G)^(1/q) times above it.
/// Repeated squaring with trace normalisation keeps every entry in [0, 1].
/// `work` must be a k x k scratch matrix (no allocation happens here).
double spectral_norm_sq_upper_bound(const Eigen::Ref<const Eigen::MatrixXd>& gram, int squarings,
                                    Eigen::Ref<Eigen::MatrixXd> work_a, Eigen::Ref<Eigen::MatrixXd> work_b);

}  // namespace colearn::collaborative
