// The Gram matrix of V_j S_j for `kernels: fast` (README.md in this folder): the k rows
// of M = V_j S_j are stored with their length padded to a cache line (zeros), and every
// entry G_ij = M_i . M_j is a dot product of whole cache lines in one fixed order: two
// lane-wise accumulators over alternating cache lines, added, then the lanes summed by
// halves. Four entries of a row go together so M_i is loaded once for them. Same
// mathematics as the reference path (one Eigen dot product per entry), another rounding
// order; the relative error of every entry stays below (n + 1) epsilon of |M_i| . |M_j|.
#pragma once

#include <cstring>

#include <Eigen/Core>

#include "column_kernels.hpp"

namespace colearn::collaborative {

namespace gram_detail {

template <class T>
using Line = typename CacheLine<T>::Vector;

/// Sum of the lanes of one cache line, by halves (fixed order).
template <class T>
inline T sum_lanes(const Line<T>& v) {
  constexpr int kLanes = CacheLine<T>::kLanes;
  T lanes[kLanes];
  std::memcpy(lanes, &v, sizeof(v));
  for (int width = kLanes / 2; width >= 1; width /= 2)
    for (int i = 0; i < width; ++i) lanes[i] = lanes[i] + lanes[i + width];
  return lanes[0];
}

/// g[q] = m_i . m_{j0 + q} for q < kCount, over `lines` cache lines of each row.
template <class T, int kCount>
inline void row_dots(const T* m, Index ld, Index i, Index j0, Index lines, T* g) {
  using V = Line<T>;
  constexpr int kLanes = CacheLine<T>::kLanes;
  V even[kCount], odd[kCount];
  for (int q = 0; q < kCount; ++q) even[q] = odd[q] = V{};
  const T* mi = m + i * ld;
  Index line = 0;
  for (; line + 2 <= lines; line += 2) {
    V a0, a1;
    std::memcpy(&a0, mi + line * kLanes, sizeof(V));
    std::memcpy(&a1, mi + (line + 1) * kLanes, sizeof(V));
    for (int q = 0; q < kCount; ++q) {
      const T* mj = m + (j0 + q) * ld + line * kLanes;
      V b0, b1;
      std::memcpy(&b0, mj, sizeof(V));
      std::memcpy(&b1, mj + kLanes, sizeof(V));
      even[q] = even[q] + a0 * b0;
      odd[q] = odd[q] + a1 * b1;
    }
  }
  if (line < lines) {
    V a0;
    std::memcpy(&a0, mi + line * kLanes, sizeof(V));
    for (int q = 0; q < kCount; ++q) {
      V b0;
      std::memcpy(&b0, m + (j0 + q) * ld + line * kLanes, sizeof(V));
      even[q] = even[q] + a0 * b0;
    }
  }
  for (int q = 0; q < kCount; ++q) g[q] = sum_lanes<T>(even[q] + odd[q]);
}

}  // namespace gram_detail

/// G (k x k, column-major, symmetric) = M M^T for the k rows of M at stride `ld` (a
/// multiple of a cache line, zero beyond the row's length).
template <class T>
void gram_of_rows(const T* m, Index k, Index ld, T* g) {
  const Index lines = ld / CacheLine<T>::kLanes;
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
