// EngineT: alpha d_j(k) of each sub-system (SPEC.md section 3,
// docs/learner-collaborative.md): the norm of V_j S_j that the gain rule bounds.
#include <limits>

#include "engine_impl.hpp"
#include "gram_kernel.hpp"

namespace colearn::collaborative {

template <class T>
double EngineT<T>::sub_alpha_d(Layer& L, const Vec& x_in, const Vec& x_next, const PhaseGains& g, bool screen) {
  double alpha_d = g.alpha_v * static_cast<double>(x_next.squaredNorm());
  if (g.alpha > 0.0 && g.alpha_v > 0.0) {
    const double vs_sq = screen                          ? screening_sq(L)
                         : g.norm == GainNorm::Frobenius ? frobenius_sq(L)
                         : L.vs_lines.size() > 0      ? spectral_sq_fast(L, g.power_iterations)
                                                      : spectral_sq(L, g.power_iterations);
    alpha_d += g.alpha * g.alpha / g.alpha_v * static_cast<double>(x_in.squaredNorm()) * vs_sq;
  }
  return alpha_d;
}

template <class T>
double EngineT<T>::frobenius_sq(Layer& L) {
  L.column_sq.noalias() = L.V.leftCols(L.units).colwise().squaredNorm().transpose();
  return static_cast<double>(L.ds.cwiseAbs2().dot(L.column_sq));
}

template <class T>
double EngineT<T>::screening_sq(Layer& L) {
  // ||M||_2^2 <= ||M||_F^2 = tr(G) for M = V_j S_j. The spectral bound returns at most
  // (1 + 2 h eps) tr(G_computed) (1 + 1e-12) (its squarings only shrink tr(G); `fast` adds
  // gamma_{h+2} tr(G)); tr(G_computed) and the Frobenius sum computed here are both sums of
  // non-negative terms, within gamma_{h+P+2} of the true tr(G). Eight times that width
  // covers all of it with room to spare (h = 150, P = 10, float: a factor 1 + 1.5e-4).
  const double n = static_cast<double>(L.units + out_ + 2);
  const double widen = 1.0 + 8.0 * n * static_cast<double>(std::numeric_limits<T>::epsilon()) + 1e-9;
  return frobenius_sq(L) * widen;
}

template <class T>
double EngineT<T>::spectral_sq(Layer& L, int squarings) {
  L.vs.noalias() = L.V.leftCols(L.units) * L.ds.asDiagonal();
  // Symmetric Gram matrix of the smaller side, by contiguous dot products.
  const Index k = L.gram_t.rows();
  for (Index i = 0; i < k; ++i)
    for (Index j = 0; j <= i; ++j) {
      const T g = out_ <= L.units ? L.vs.row(i).dot(L.vs.row(j)) : L.vs.col(i).dot(L.vs.col(j));
      L.gram_t(i, j) = g;
      L.gram_t(j, i) = g;
    }
  L.gram = L.gram_t.template cast<double>();
  const double rounding = 1.0 + 2.0 * static_cast<double>(L.units) * std::numeric_limits<T>::epsilon();
  return rounding * spectral_norm_sq_upper_bound(L.gram, squarings, L.work_a, L.work_b);
}

template <class T>
double EngineT<T>::spectral_sq_fast(Layer& L, int squarings) {
  L.vs_lines.leftCols(L.units).noalias() = L.V.leftCols(L.units) * L.ds.asDiagonal();
  const Index k = L.gram_t.rows();
  gram_of_rows(L.vs_lines.data(), k, L.vs_lines.cols(), L.gram_t.data());
  L.gram = L.gram_t.template cast<double>();
  // |G_computed - G| <= gamma |M| |M|^T entrywise (M = V_j S_j, formed and summed in T),
  // and || |M| |M|^T ||_2 <= || M ||_F^2 = tr(G) (up to the same factor).
  const double n_eps = static_cast<double>(L.units + 2) * std::numeric_limits<T>::epsilon();
  const double gamma = n_eps / (1.0 - n_eps);
  const double trace = L.gram.trace();
  return spectral_norm_sq_upper_bound(L.gram, squarings, L.work_a, L.work_b) + gamma * (1.0 + gamma) * trace;
}

template double EngineT<float>::sub_alpha_d(Layer&, const Vec&, const Vec&, const PhaseGains&, bool);
template double EngineT<double>::sub_alpha_d(Layer&, const Vec&, const Vec&, const PhaseGains&, bool);

}  // namespace colearn::collaborative
