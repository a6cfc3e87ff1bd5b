// The Gram matrix of V_j S_j for `kernels: fast` (README.md in this folder): the k rows
// of M = V_j S_j are stored with their length padded to a cache line (zeros), and every
// entry G_ij = M_i . M_j is a dot product of whole packets in one fixed order: two
// lane-wise accumulators over alternating packets, added, then the lanes summed (Eigen's
// packet primitives, so every ISA Eigen supports). Four entries of a row go together so
// M_i is loaded once for them. Same
// mathematics as the reference path (one Eigen dot product per entry), another rounding
// order; the relative error of every entry stays below (n + 1) epsilon of |M_i| . |M_j|.
#pragma once

#include <Eigen/Core>


namespace colearn::collaborative {

using Eigen::Index;

namespace gram_detail {

/// g[q] = m_i . m_{j0 + q} for q < kCount, over `packets` packets of each row: two
/// accumulators over alternating packets, added, then Eigen's predux over the lanes.
template <class T, int kCount>
inline void row_dots(const T* m, Index ld, Index i, Index j0, Index packets, T* g) {
  using Packet = typename Eigen::internal::packet_traits<T>::type;
  constexpr Index kLanes = Eigen::internal::packet_traits<T>::size;
  using Eigen::internal::padd;
  using Eigen::internal::pload;
  using Eigen::internal::pmadd;
  Packet even[kCount], odd[kCount];
  for (int q = 0; q < kCount; ++q) even[q] = odd[q] = Eigen::internal::pset1<Packet>(T(0));
  const T* mi = m + i * ld;
  Index p = 0;
  for (; p + 2 <= packets; p += 2) {
    const Packet a0 = pload<Packet>(mi + p * kLanes), a1 = pload<Packet>(mi + (p + 1) * kLanes);
    for (int q = 0; q < kCount; ++q) {
      const T* mj = m + (j0 + q) * ld + p * kLanes;
      even[q] = pmadd(a0, pload<Packet>(mj), even[q]);
      odd[q] = pmadd(a1, pload<Packet>(mj + kLanes), odd[q]);
    }
  }
  if (p < packets) {
    const Packet a0 = pload<Packet>(mi + p * kLanes);
    for (int q = 0; q < kCount; ++q) even[q] = pmadd(a0, pload<Packet>(m + (j0 + q) * ld + p * kLanes), even[q]);
  }
  // GCC 12 reports its own _mm512_extractf64x4_pd (inside Eigen's predux) as reading an
  // uninitialised variable: a known false positive of that header.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
  for (int q = 0; q < kCount; ++q) g[q] = Eigen::internal::predux(padd(even[q], odd[q]));
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
}

}  // namespace gram_detail

/// G (k x k, column-major, symmetric) = M M^T for the k rows of M at stride `ld` (a
/// multiple of a cache line, zero beyond the row's length; M aligned to a cache line).
template <class T>
void gram_of_rows(const T* m, Index k, Index ld, T* g) {
  const Index lines = ld / Eigen::internal::packet_traits<T>::size;
  T dots[4];
  for (Index i = 0; i < k; ++i) {
    Index j = 0;
    for (; j + 4 <= i + 1; j += 4) {
      gram_detail::row_dots<T, 4>(m, ld, i, j, lines, dots);
      for (int q = 0; q < 4; ++q) g[i + (j + q) * k] = g[(j + q) + i * k] = dots[q];
    }
    for (; j <= i; ++j) {
      gram_detail::row_dots<T, 1>(m, ld, i, j, lines, dots);
      g[i + j * k] = g[j + i * k] = dots[0];
    }
  }
}

}  // namespace colearn::collaborative
