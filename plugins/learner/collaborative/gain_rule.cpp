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
  // The stable set is open (q < q*), and the rounded cosine can lie above the true one
  // (2 cos(pi/3) rounds to 1 + 2^-52): 4 ulps down, so that a q exactly at the limit,
  // e.g. the paper's rule at its bound (q = 2 kappa = 1) with d = 1, is never certified.
  double limit = 2.0 * std::cos(d * M_PI / (2.0 * d + 1.0));
  for (int ulp = 0; ulp < 4; ++ulp) limit = std::nextafter(limit, 0.0);
  return limit;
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

/// a <- (a * a) / c for a symmetric 16 x 16 `a` that is zero outside its first K columns
/// and rows. Only those K columns are formed (the rest stay 0), each entry as one FMA
/// chain over l = 0..K-1 in order, with Eigen's own packet multiply-add: the sum Eigen's
/// 16 x 16 product forms (the zero terms l >= K add exactly 0), so the result is the same
/// bit for bit (tested), at a sixth of the work for K = 10, with every column's chain in
/// registers and no packing.
template <int K>
void square_and_scale(M16& a, double c) {
  using Packet = Eigen::internal::packet_traits<double>::type;
  constexpr int kLanes = Eigen::internal::packet_traits<double>::size;
  constexpr int kPackets = (16 + kLanes - 1) / kLanes;  // a column of 16 rows
  constexpr int kUsed = (K + kLanes - 1) / kLanes;      // the packets holding rows 0..K-1
  Packet cols[K][kUsed];
  for (int j = 0; j < K; ++j)
    for (int r = 0; r < kUsed; ++r) cols[j][r] = Eigen::internal::pset1<Packet>(0.0);
  for (int l = 0; l < K; ++l) {
    Packet a_col[kUsed];
    for (int r = 0; r < kUsed; ++r) a_col[r] = Eigen::internal::pload<Packet>(a.data() + 16 * l + kLanes * r);
    for (int j = 0; j < K; ++j) {
      const Packet b = Eigen::internal::pset1<Packet>(a(l, j));
      for (int r = 0; r < kUsed; ++r) cols[j][r] = Eigen::internal::pmadd(a_col[r], b, cols[j][r]);
    }
  }
  const Packet divisor = Eigen::internal::pset1<Packet>(c);
  for (int j = 0; j < K; ++j)
    for (int r = 0; r < kPackets; ++r)
      Eigen::internal::pstore(a.data() + 16 * j + kLanes * r,
                              r < kUsed ? Eigen::internal::pdiv(cols[j][r], divisor) : Eigen::internal::pset1<Packet>(0.0));
}

void square_and_scale(M16& a, int k, double c) {
  switch (k) {
    case 1: return square_and_scale<1>(a, c);
    case 2: return square_and_scale<2>(a, c);
    case 3: return square_and_scale<3>(a, c);
    case 4: return square_and_scale<4>(a, c);
    case 5: return square_and_scale<5>(a, c);
    case 6: return square_and_scale<6>(a, c);
    case 7: return square_and_scale<7>(a, c);
    case 8: return square_and_scale<8>(a, c);
    case 9: return square_and_scale<9>(a, c);
    case 10: return square_and_scale<10>(a, c);
    case 11: return square_and_scale<11>(a, c);
    case 12: return square_and_scale<12>(a, c);
    case 13: return square_and_scale<13>(a, c);
    case 14: return square_and_scale<14>(a, c);
    case 15: return square_and_scale<15>(a, c);
    default: return square_and_scale<16>(a, c);
  }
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
