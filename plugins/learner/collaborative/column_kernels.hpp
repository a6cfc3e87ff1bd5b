// The W_j column kernels of the collaborative learner (docs/PERFORMANCE.md): W_j is
// column-major with its rows padded to a cache line (ld rows), so column c is the
// contiguous, aligned vector that input x_j[c] scales.
#pragma once

#include <Eigen/Core>

namespace colearn::collaborative {

using Eigen::Index;

// A pass visits a list of columns of W_j (length ld each, padded rows included), four at a
// time so that z and delta are loaded once per four columns. Per element the operations
// are, in column order, w <- w + delta a_c (law 14, deferred) and z <- z + w b_c (the
// forward). The fused pass, the update-only pass and the forward-only pass all apply
// exactly this sequence, so any split between them gives the same numbers bit for bit;
// a skipped column has a_c = b_c = 0, where both operations are exact no-ops.

template <class T, bool kUpdate, bool kForward>
inline void columns_pass4(T* __restrict w0, T* __restrict w1, T* __restrict w2, T* __restrict w3,
                          const T* __restrict delta, const T* a, T* __restrict z, const T* b, Index ld) {
  w0 = static_cast<T*>(__builtin_assume_aligned(w0, 64));
  w1 = static_cast<T*>(__builtin_assume_aligned(w1, 64));
  w2 = static_cast<T*>(__builtin_assume_aligned(w2, 64));
  w3 = static_cast<T*>(__builtin_assume_aligned(w3, 64));
  const T a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3];
  const T b0 = b[0], b1 = b[1], b2 = b[2], b3 = b[3];
#pragma GCC ivdep
  for (Index i = 0; i < ld; ++i) {
    T v0 = w0[i], v1 = w1[i], v2 = w2[i], v3 = w3[i];
    if constexpr (kUpdate) {
      const T d = delta[i];
      v0 = v0 + d * a0;
      v1 = v1 + d * a1;
      v2 = v2 + d * a2;
      v3 = v3 + d * a3;
      w0[i] = v0;
      w1[i] = v1;
      w2[i] = v2;
      w3[i] = v3;
    }
    if constexpr (kForward) {
      T acc = z[i];
      acc = acc + v0 * b0;
      acc = acc + v1 * b1;
      acc = acc + v2 * b2;
      acc = acc + v3 * b3;
      z[i] = acc;
    }
  }
}

template <class T, bool kUpdate, bool kForward>
inline void columns_pass1(T* __restrict w, const T* __restrict delta, T a, T* __restrict z, T b, Index ld) {
  w = static_cast<T*>(__builtin_assume_aligned(w, 64));
#pragma GCC ivdep
  for (Index i = 0; i < ld; ++i) {
    T v = w[i];
    if constexpr (kUpdate) {
      v = v + delta[i] * a;
      w[i] = v;
    }
    if constexpr (kForward) z[i] = z[i] + v * b;
  }
}

/// Applies the pass to columns cols[0..n) of W (ld rows each). a / b are the per-column
/// pending inputs (update) and inputs (forward), indexed by column.
template <class T, bool kUpdate, bool kForward>
void columns_pass(T* W, Index ld, const Index* cols, Index n, const T* delta, const T* a, T* z, const T* b) {
  Index k = 0;
  T a4[4] = {}, b4[4] = {};
  for (; k + 4 <= n; k += 4) {
    for (int q = 0; q < 4; ++q) {
      if constexpr (kUpdate) a4[q] = a[cols[k + q]];
      if constexpr (kForward) b4[q] = b[cols[k + q]];
    }
    columns_pass4<T, kUpdate, kForward>(W + cols[k] * ld, W + cols[k + 1] * ld, W + cols[k + 2] * ld,
                                        W + cols[k + 3] * ld, delta, a4, z, b4, ld);
  }
  for (; k < n; ++k)
    columns_pass1<T, kUpdate, kForward>(W + cols[k] * ld, delta, kUpdate ? a[cols[k]] : T(0), z,
                                        kForward ? b[cols[k]] : T(0), ld);
}

}  // namespace colearn::collaborative
