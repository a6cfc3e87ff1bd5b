#include "gain_rule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace colearn::collaborative {

GainDecision decide_gain(const GainInputs& in) {
  GainDecision g;
  g.bound = in.alpha_d > 0.0 ? in.kappa * in.stability_limit / (in.slope_bound * in.alpha_d)
                             : std::numeric_limits<double>::infinity();
  if (in.bounded && g.bound < in.l0) {
    g.gain = g.bound;
    g.bound_active = true;
  } else {
    g.gain = in.l0;
  }
  g.margin = 1.0 - in.slope_bound * in.alpha_d * g.gain / 2.0;
  g.loop_margin = 1.0 - in.slope_bound * in.alpha_d * g.gain / in.loop_limit;
  return g;
}

double delay_stability_limit(int delay_steps) {
  if (delay_steps <= 0) return 2.0;
  const double d = static_cast<double>(delay_steps);
  return 2.0 * std::cos(d * M_PI / (2.0 * d + 1.0));
}

namespace {
/// out = a * a for a symmetric k x k column-major matrix (plain loops: k is ~10, where a
/// library product's dispatch costs more than the arithmetic).
void square_symmetric(const double* a, double* out, Eigen::Index k) {
  for (Eigen::Index j = 0; j < k; ++j) {
    double* col = out + j * k;
    for (Eigen::Index i = 0; i < k; ++i) col[i] = 0.0;
    for (Eigen::Index l = 0; l < k; ++l) {
      const double b = a[j * k + l];  // a(l, j)
      const double* a_col = a + l * k;
      for (Eigen::Index i = 0; i < k; ++i) col[i] += a_col[i] * b;
    }
  }
}

using M16 = Eigen::Matrix<double, 16, 16>;

/// a <- (a * a) / c for a symmetric 16 x 16 `a` that is zero outside its first k columns
/// and rows. Only those k columns are formed (the rest stay 0), each entry as one FMA
/// chain over l = 0..k-1 in order: the sum Eigen's 16 x 16 product forms (the zero terms
/// l >= k add exactly 0), so the result is the same bit for bit (tested) at a sixth of
/// the work and without the general product's packing. std::fma, not a * b + c: the
/// compiler contracts the latter only where it chooses to.
void square_and_scale(M16& a, int k, double c) {
  double product[16 * 16];
  for (int j = 0; j < k; ++j) {
    double* col = product + 16 * j;
    for (int i = 0; i < 16; ++i) col[i] = 0.0;
    for (int l = 0; l < k; ++l) {
      const double b = a(l, j);
      const double* a_col = a.data() + 16 * l;
      for (int i = 0; i < 16; ++i) col[i] = std::fma(a_col[i], b, col[i]);  // as Eigen's pmadd
    }
  }
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < 16; ++i) a(i, j) = product[16 * j + i] / c;
}

/// The same iteration on a zero-padded 16 x 16 copy (padding adds zero eigenvalues only):
/// fixed sizes let the compiler unroll and vectorise the squarings completely.
double bound_fixed16(const Eigen::Ref<const Eigen::MatrixXd>& gram, double trace, int squarings) {
  M16 a = M16::Zero();
  a.topLeftCorner(gram.rows(), gram.cols()) = gram / trace;
  const int k = static_cast<int>(gram.rows());
  double log_bound = std::log(trace);
  double exponent = 1.0;
  for (int i = 1; i <= squarings; ++i) {
    const double c = a.squaredNorm();
    if (!(c > 0.0)) break;
    exponent *= 0.5;
    log_bound += exponent * std::log(c);
    if (i == squarings) break;
    square_and_scale(a, k, c);
  }
  return std::exp(log_bound);
}
}  // namespace

double spectral_norm_sq_upper_bound(const Eigen::Ref<const Eigen::MatrixXd>& gram, int squarings,
                                    Eigen::Ref<Eigen::MatrixXd> work_a, Eigen::Ref<Eigen::MatrixXd> work_b) {
  const Eigen::Index k = gram.rows();
  const double trace = gram.trace();
  if (std::isnan(trace)) return trace;  // passed on: the caller reports NonFinite
  if (trace <= 0.0 || squarings == 0) return std::max(trace, 0.0);
  if (work_a.outerStride() != k || work_b.outerStride() != k)
    throw std::invalid_argument("spectral_norm_sq_upper_bound: work matrices must be contiguous k x k");
  // A_0 = G / tr(G); A_i = A_{i-1}^2 / c_i with c_i = tr(A_{i-1}^2) = ||A_{i-1}||_F^2 (A
  // symmetric), so that tr(G^(2^t))^(1/2^t) = tr(G) * prod_{i=1..t} c_i^(1/2^i). The last
  // square is never formed: only its trace is needed.
  if (k <= 16) return bound_fixed16(gram, trace, squarings);
  work_a = gram / trace;
  double log_bound = std::log(trace);
  double exponent = 1.0;
  for (int i = 1; i <= squarings; ++i) {
    const double c = work_a.squaredNorm();
    if (!(c > 0.0)) break;  // all mass in round-off: the bound so far holds
    exponent *= 0.5;
    log_bound += exponent * std::log(c);
    if (i == squarings) break;
    square_symmetric(work_a.data(), work_b.data(), k);
    work_a = work_b / c;
  }
  return std::exp(log_bound);
}

}  // namespace colearn::collaborative
