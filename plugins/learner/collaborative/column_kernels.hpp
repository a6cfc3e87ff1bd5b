// The W_j column kernels of the collaborative learner (docs/PERFORMANCE.md): W_j is
// column-major with its rows padded to a cache line (ld rows), so column c is the
// contiguous, aligned vector that input x_j[c] scales.
#pragma once

#include <algorithm>
#include <cstring>

#include <Eigen/Core>

namespace colearn::collaborative {

using Eigen::Index;

// A pass visits a list of columns of W_j (length ld each, padded rows included). Per
// element the operations are, in column order, w <- w + delta a_c (law 14, deferred) and
// z <- z + w b_c (the forward). The fused pass, the update-only pass and the forward-only
// pass all apply exactly this sequence, so any split between them gives the same numbers
// bit for bit; a skipped column has a_c = b_c = 0, where both operations are exact no-ops.
//
// The rows go in blocks of up to kMaxBlockVectors cache lines whose z and delta stay in
// registers while the block sweeps every listed column: per W element one load, one store
// and two FMAs, nothing else (z and delta are not reloaded per column). The order of the
// operations on each element is the same as column by column, so the numbers are too.

/// One cache line of T as a GCC/Clang vector (a zmm register with AVX-512; the compiler
/// splits it into narrower registers elsewhere).
template <class T>
struct CacheLine {
  static constexpr int kLanes = static_cast<int>(64 / sizeof(T));
  typedef T Vector __attribute__((vector_size(64)));
};

#if defined(__AVX512F__)
constexpr int kMaxBlockVectors = 8;  // 8 z + 8 delta of the 32 zmm registers
#else
constexpr int kMaxBlockVectors = 2;  // 2 x 2 ymm each for z and delta of the 16 registers
#endif

template <class T, int kVectors, bool kUpdate, bool kForward>
inline void row_block_pass(T* W, Index ld, const Index* cols, Index n, const T* delta, const T* a, T* z,
                           const T* b) {
  using V = typename CacheLine<T>::Vector;
  constexpr int kLanes = CacheLine<T>::kLanes;
  V z_block[kVectors], delta_block[kVectors];
  for (int r = 0; r < kVectors; ++r) {
    if constexpr (kForward) std::memcpy(&z_block[r], z + r * kLanes, sizeof(V));
    if constexpr (kUpdate) std::memcpy(&delta_block[r], delta + r * kLanes, sizeof(V));
  }
  for (Index k = 0; k < n; ++k) {
    const Index c = cols[k];
    T* w = static_cast<T*>(__builtin_assume_aligned(W + c * ld, 64));
    const T a_c = kUpdate ? a[c] : T(0);
    const T b_c = kForward ? b[c] : T(0);
#pragma GCC unroll 8
    for (int r = 0; r < kVectors; ++r) {
      V v;
      std::memcpy(&v, w + r * kLanes, sizeof(V));
      if constexpr (kUpdate) {
        v = v + delta_block[r] * a_c;
        std::memcpy(w + r * kLanes, &v, sizeof(V));
      }
      if constexpr (kForward) z_block[r] = z_block[r] + v * b_c;
    }
  }
  if constexpr (kForward)
    for (int r = 0; r < kVectors; ++r) std::memcpy(z + r * kLanes, &z_block[r], sizeof(V));
}

/// Applies the pass to columns cols[0..n) of W (ld rows each, ld a multiple of a cache
/// line). a / b are the per-column pending inputs (update) and inputs (forward), indexed
/// by column; z is added to (the caller zeroes it for a fresh product).
template <class T, bool kUpdate, bool kForward>
void columns_pass(T* W, Index ld, const Index* cols, Index n, const T* delta, const T* a, T* z, const T* b) {
  constexpr Index kLanes = CacheLine<T>::kLanes;
  for (Index r0 = 0; r0 < ld;) {
    // The largest block that fits: one sweep over the columns for W_j of up to
    // kMaxBlockVectors cache lines of rows (W_1 of 150 float units: 8 + 2).
    const Index vectors = std::min<Index>((ld - r0) / kLanes, kMaxBlockVectors);
    T* w = W + r0;
    const T* d = kUpdate ? delta + r0 : nullptr;
    T* zr = kForward ? z + r0 : nullptr;
    switch (vectors) {
      case 8: row_block_pass<T, 8, kUpdate, kForward>(w, ld, cols, n, d, a, zr, b); break;
      case 7: row_block_pass<T, 7, kUpdate, kForward>(w, ld, cols, n, d, a, zr, b); break;
      case 6: row_block_pass<T, 6, kUpdate, kForward>(w, ld, cols, n, d, a, zr, b); break;
      case 5: row_block_pass<T, 5, kUpdate, kForward>(w, ld, cols, n, d, a, zr, b); break;
      case 4: row_block_pass<T, 4, kUpdate, kForward>(w, ld, cols, n, d, a, zr, b); break;
      case 3: row_block_pass<T, 3, kUpdate, kForward>(w, ld, cols, n, d, a, zr, b); break;
      case 2: row_block_pass<T, 2, kUpdate, kForward>(w, ld, cols, n, d, a, zr, b); break;
      default: row_block_pass<T, 1, kUpdate, kForward>(w, ld, cols, n, d, a, zr, b); break;
    }
    r0 += vectors * kLanes;
  }
}

}  // namespace colearn::collaborative
