// The W_j column kernels of the collaborative learner (docs/PERFORMANCE.md): W_j is
// column-major with its rows padded to a cache line (ld rows), so column c is the
// contiguous, aligned vector that input x_j[c] scales.
//
// This header is compiled twice: once with the build's instruction set
// (column_kernels_build.cpp) and, on x86-64, once more for AVX-512
// (column_kernels_avx512.cpp), chosen at run time (column_kernel_table.hpp). It therefore
// includes no Eigen and nothing else with inline functions that the two compilations would
// emit with different instructions under one name, and it puts its templates in an inline
// namespace named after the instruction set, so the two sets never share a symbol.
#pragma once

#include <cstddef>

#if defined(__FMA__)
#include <immintrin.h>  // its functions are always inlined, never emitted under a shared name
#endif

#if defined(__AVX512F__)
#define COLEARN_KERNEL_ISA isa_avx512
#elif defined(__AVX__)
#define COLEARN_KERNEL_ISA isa_avx
#else
#define COLEARN_KERNEL_ISA isa_baseline
#endif

namespace colearn::collaborative {
inline namespace COLEARN_KERNEL_ISA {

using Index = std::ptrdiff_t;  // Eigen::Index

// No std::min or std::memcpy here: an out-of-line copy of a standard template compiled in
// the AVX-512 file would share its name with the build's copy, and the linker keeps one.
constexpr Index min_index(Index a, Index b) { return b < a ? b : a; }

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

/// One cache line of T: the rows of W_j go in whole cache lines.
template <class T>
struct CacheLine {
  static constexpr int kLanes = static_cast<int>(64 / sizeof(T));
};

// The widest vector register of the build, as a GCC/Clang vector type: a zmm with AVX-512,
// a ymm with AVX (the portable x86-64-v3 build), an xmm otherwise. The kernels hold a
// cache line as 64 / kRegisterBytes of them. (A 64-byte vector type on a build without
// AVX-512 is split by the compiler's generic lowering, which builds every broadcast of a
// scalar through the stack: 16 scalar stores and a reload per column, a store-forwarding
// stall that made the pass ~10x slower on the portable build. The operations per element
// are lane-wise, so the register width does not change a single bit.)
#if defined(__AVX512F__)
#define COLEARN_REGISTER_BYTES 64
#elif defined(__AVX__)
#define COLEARN_REGISTER_BYTES 32
#else
#define COLEARN_REGISTER_BYTES 16
#endif
constexpr int kRegisterBytes = COLEARN_REGISTER_BYTES;
constexpr int kRegistersPerLine = 64 / kRegisterBytes;

template <class T>
struct Register {
  static constexpr int kLanes = static_cast<int>(kRegisterBytes / sizeof(T));
  typedef T Vector __attribute__((vector_size(COLEARN_REGISTER_BYTES)));
};

/// a * b + c in every lane, rounded once: an FMA instruction wherever the build has FMA.
/// Written out rather than left to the compiler's contraction of `a * b + c`, which GCC
/// and clang decide differently, and clang differently for ymm and zmm code (seen under
/// the sanitizer build: a 1-line block differed); the passes' numbers must not depend on
/// either. Without FMA (COLEARN_ARCH=none) a multiply and an add, which nothing contracts.
/// V is always Register<T>::Vector, a register of the build's width.
template <class V, class T>
inline V multiply_add(V a, T b, V c) {
  static_assert(sizeof(V) == kRegisterBytes, "a register of the build's width");
#if defined(__AVX512F__)
  if constexpr (sizeof(T) == 4)
    return reinterpret_cast<V>(_mm512_fmadd_ps(reinterpret_cast<__m512>(a), _mm512_set1_ps(b), reinterpret_cast<__m512>(c)));
  else
    return reinterpret_cast<V>(_mm512_fmadd_pd(reinterpret_cast<__m512d>(a), _mm512_set1_pd(b), reinterpret_cast<__m512d>(c)));
#elif defined(__FMA__)
  if constexpr (sizeof(T) == 4)
    return reinterpret_cast<V>(_mm256_fmadd_ps(reinterpret_cast<__m256>(a), _mm256_set1_ps(b), reinterpret_cast<__m256>(c)));
  else
    return reinterpret_cast<V>(_mm256_fmadd_pd(reinterpret_cast<__m256d>(a), _mm256_set1_pd(b), reinterpret_cast<__m256d>(c)));
#else
  return a * b + c;
#endif
}

#if defined(__AVX512F__)
constexpr int kMaxBlockVectors = 8;   // 8 z + 8 delta of the 32 zmm registers
constexpr int kMaxForwardLines = 10;  // a forward-only pass: 10 z (a whole W_1 column of 160 floats)
// A forward-only pass prefetches the column this many ahead: 3-8 % faster pretraining and
// deferred forwards with AVX-512 (docs/PERFORMANCE.md). The fused pass was not faster with
// a prefetch, nor the AVX2 passes, so they do without.
constexpr int kPrefetchForward = 4;
#else
constexpr int kPrefetchForward = 0;
constexpr int kMaxBlockVectors = 2;  // 2 x 2 ymm each for z and delta of the 16 registers (AVX)
constexpr int kMaxForwardLines = 6;  // a forward-only pass keeps no delta: 6 x 2 ymm of z
#endif

/// Cache lines in the next block of rows when `lines` are left and a block holds at most
/// `most`: as even as that allows (10 lines, at most 6: 5 + 5). Each row's z is one chain
/// of FMAs over the columns, so a block of more lines keeps more independent chains in
/// flight per column; the blocking never changes the operations on an element.
inline Index block_lines(Index lines, Index most) {
  const Index blocks = (lines + most - 1) / most;
  return (lines + blocks - 1) / blocks;
}

/// What the kernels may assume of a column's address. The engine's W_j starts on a cache
/// line (engine_setup.cpp), but the kernels also run on copies in Eigen's storage (16-byte
/// aligned at least) for weights() and save(); promising more than the caller gives is
/// undefined behaviour (UBSan, docs/fuzzing.md). With AVX the loads are unaligned-tolerant
/// anyway, so what the cache-line start buys is speed, not correctness.
constexpr std::size_t kColumnAlignment = 16;

template <class T, int kLines, bool kUpdate, bool kForward, bool kAll>
inline void row_block_pass(T* W, Index ld, const Index* cols, Index n, const T* delta, const T* a, T* z,
                           const T* b) {
  using V = typename Register<T>::Vector;
  constexpr int kLanes = Register<T>::kLanes;
  constexpr int kVectors = kLines * kRegistersPerLine;  // registers per block
  V z_block[kVectors], delta_block[kVectors];
  for (int r = 0; r < kVectors; ++r) {
    if constexpr (kForward) __builtin_memcpy(&z_block[r], z + r * kLanes, sizeof(V));
    if constexpr (kUpdate) __builtin_memcpy(&delta_block[r], delta + r * kLanes, sizeof(V));
  }
  for (Index k = 0; k < n; ++k) {
    const Index c = kAll ? k : cols[k];
    T* w = static_cast<T*>(__builtin_assume_aligned(W + c * ld, kColumnAlignment));
    const T a_c = kUpdate ? a[c] : T(0);
    const T b_c = kForward ? b[c] : T(0);
    if constexpr (!kUpdate && kPrefetchForward > 0) {
      // A forward alone: the lines of the column kPrefetchForward ahead (the list's, so
      // zero-skipping prefetches what it will read). Never changes a number.
      if (k + kPrefetchForward < n) {
        const T* ahead = W + (kAll ? k + kPrefetchForward : cols[k + kPrefetchForward]) * ld;
        for (int line = 0; line < kLines; ++line) __builtin_prefetch(ahead + line * CacheLine<T>::kLanes);
      }
    }
#pragma GCC unroll 16
    for (int r = 0; r < kVectors; ++r) {
      V v;
      __builtin_memcpy(&v, w + r * kLanes, sizeof(V));
      if constexpr (kUpdate) {
        v = multiply_add(delta_block[r], a_c, v);
        __builtin_memcpy(w + r * kLanes, &v, sizeof(V));
      }
      if constexpr (kForward) z_block[r] = multiply_add(v, b_c, z_block[r]);
    }
  }
  if constexpr (kForward)
    for (int r = 0; r < kVectors; ++r) __builtin_memcpy(z + r * kLanes, &z_block[r], sizeof(V));
}

template <class T, bool kUpdate, bool kForward, bool kAll>
void columns_pass_blocks(T* W, Index ld, const Index* cols, Index n, const T* delta, const T* a, T* z, const T* b) {
  constexpr Index kLanes = CacheLine<T>::kLanes;
  for (Index r0 = 0; r0 < ld;) {
    // One sweep over the columns per block of rows: up to kMaxBlockVectors cache lines
    // when updating, kMaxForwardLines for a forward alone.
    const Index vectors = block_lines((ld - r0) / kLanes, kUpdate ? kMaxBlockVectors : kMaxForwardLines);
    T* w = W + r0;
    const T* d = kUpdate ? delta + r0 : nullptr;
    T* zr = kForward ? z + r0 : nullptr;
    switch (vectors) {
      case 10:  // forward-only blocks may be wider (kMaxForwardLines)
        if constexpr (!kUpdate) row_block_pass<T, 10, false, kForward, kAll>(w, ld, cols, n, d, a, zr, b);
        break;
      case 9:
        if constexpr (!kUpdate) row_block_pass<T, 9, false, kForward, kAll>(w, ld, cols, n, d, a, zr, b);
        break;
      case 8: row_block_pass<T, 8, kUpdate, kForward, kAll>(w, ld, cols, n, d, a, zr, b); break;
      case 7: row_block_pass<T, 7, kUpdate, kForward, kAll>(w, ld, cols, n, d, a, zr, b); break;
      case 6: row_block_pass<T, 6, kUpdate, kForward, kAll>(w, ld, cols, n, d, a, zr, b); break;
      case 5: row_block_pass<T, 5, kUpdate, kForward, kAll>(w, ld, cols, n, d, a, zr, b); break;
      case 4: row_block_pass<T, 4, kUpdate, kForward, kAll>(w, ld, cols, n, d, a, zr, b); break;
      case 3: row_block_pass<T, 3, kUpdate, kForward, kAll>(w, ld, cols, n, d, a, zr, b); break;
      case 2: row_block_pass<T, 2, kUpdate, kForward, kAll>(w, ld, cols, n, d, a, zr, b); break;
      default: row_block_pass<T, 1, kUpdate, kForward, kAll>(w, ld, cols, n, d, a, zr, b); break;
    }
    r0 += vectors * kLanes;
  }
}

/// Applies the pass to columns cols[0..n) of W (ld rows each, ld a multiple of a cache
/// line), or to columns 0..n-1 when cols is null (the dense case: no index to load per
/// column, which with AVX-512 let a forward alone run ~1.7x faster here). a / b are the
/// per-column pending inputs (update) and inputs (forward), indexed by column; z is added
/// to (the caller zeroes it for a fresh product).
template <class T, bool kUpdate, bool kForward>
void columns_pass(T* W, Index ld, const Index* cols, Index n, const T* delta, const T* a, T* z, const T* b) {
  if (cols == nullptr)
    columns_pass_blocks<T, kUpdate, kForward, true>(W, ld, cols, n, delta, a, z, b);
  else
    columns_pass_blocks<T, kUpdate, kForward, false>(W, ld, cols, n, delta, a, z, b);
}

// --- the rank-p pass of update: deferred -------------------------------------------------
// The p pending rank-1 updates delta_i x_i^T (i = 0..p-1, oldest first) are applied in one
// pass: per element w <- w + delta_0 x_0[c] + ... + delta_{p-1} x_{p-1}[c], in that order,
// then (kForward) z <- z + w b_c. delta_i is the column at deltas + i * ld; x_i[c] is
// xs[c * stride + i], so one column's p inputs are contiguous. A column whose p inputs
// are all 0 is an exact no-op and may be left out of the list.

template <class T, int kLines, bool kForward, bool kAll>
inline void rank_block_pass(T* W, Index ld, const Index* cols, Index n, const T* deltas, Index p, const T* xs,
                            Index stride, T* z, const T* b) {
  using V = typename Register<T>::Vector;
  constexpr int kLanes = Register<T>::kLanes;
  constexpr int kVectors = kLines * kRegistersPerLine;  // registers per block
  V z_block[kVectors];
  if constexpr (kForward)
    for (int r = 0; r < kVectors; ++r) __builtin_memcpy(&z_block[r], z + r * kLanes, sizeof(V));
  for (Index k = 0; k < n; ++k) {
    const Index c = kAll ? k : cols[k];
    T* w = static_cast<T*>(__builtin_assume_aligned(W + c * ld, kColumnAlignment));
    const T* x_c = xs + c * stride;
    V v[kVectors];  // whole loops over r unrolled, so that v stays in registers
#pragma GCC unroll 16
    for (int r = 0; r < kVectors; ++r) __builtin_memcpy(&v[r], w + r * kLanes, sizeof(V));
    for (Index i = 0; i < p; ++i) {
      const T x_ic = x_c[i];
      const T* d = deltas + i * ld;
#pragma GCC unroll 16
      for (int r = 0; r < kVectors; ++r) {
        V dv;
        __builtin_memcpy(&dv, d + r * kLanes, sizeof(V));
        v[r] = multiply_add(dv, x_ic, v[r]);
      }
    }
#pragma GCC unroll 16
    for (int r = 0; r < kVectors; ++r) {
      __builtin_memcpy(w + r * kLanes, &v[r], sizeof(V));
      if constexpr (kForward) z_block[r] = multiply_add(v[r], b[c], z_block[r]);
    }
  }
  if constexpr (kForward)
    for (int r = 0; r < kVectors; ++r) __builtin_memcpy(z + r * kLanes, &z_block[r], sizeof(V));
}

template <class T, bool kForward, bool kAll>
void rank_columns_pass_blocks(T* W, Index ld, const Index* cols, Index n, const T* deltas, Index p, const T* xs,
                              Index stride, T* z, const T* b) {
  constexpr Index kLanes = CacheLine<T>::kLanes;
  for (Index r0 = 0; r0 < ld;) {
    const Index vectors = block_lines((ld - r0) / kLanes, kMaxBlockVectors);
    T* w = W + r0;
    const T* d = deltas + r0;
    T* zr = kForward ? z + r0 : nullptr;
    switch (vectors) {
      case 8: rank_block_pass<T, 8, kForward, kAll>(w, ld, cols, n, d, p, xs, stride, zr, b); break;
      case 7: rank_block_pass<T, 7, kForward, kAll>(w, ld, cols, n, d, p, xs, stride, zr, b); break;
      case 6: rank_block_pass<T, 6, kForward, kAll>(w, ld, cols, n, d, p, xs, stride, zr, b); break;
      case 5: rank_block_pass<T, 5, kForward, kAll>(w, ld, cols, n, d, p, xs, stride, zr, b); break;
      case 4: rank_block_pass<T, 4, kForward, kAll>(w, ld, cols, n, d, p, xs, stride, zr, b); break;
      case 3: rank_block_pass<T, 3, kForward, kAll>(w, ld, cols, n, d, p, xs, stride, zr, b); break;
      case 2: rank_block_pass<T, 2, kForward, kAll>(w, ld, cols, n, d, p, xs, stride, zr, b); break;
      default: rank_block_pass<T, 1, kForward, kAll>(w, ld, cols, n, d, p, xs, stride, zr, b); break;
    }
    r0 += vectors * kLanes;
  }
}

/// The rank-p pass over columns cols[0..n) of W (ld rows, a multiple of a cache line), or
/// columns 0..n-1 when cols is null; with kForward also z += W_new b over the same columns
/// (z is added to).
template <class T, bool kForward>
void rank_columns_pass(T* W, Index ld, const Index* cols, Index n, const T* deltas, Index p, const T* xs,
                       Index stride, T* z, const T* b) {
  if (cols == nullptr)
    rank_columns_pass_blocks<T, kForward, true>(W, ld, cols, n, deltas, p, xs, stride, z, b);
  else
    rank_columns_pass_blocks<T, kForward, false>(W, ld, cols, n, deltas, p, xs, stride, z, b);
}

/// q_i = sum over the listed columns (all n when cols is null) of xs[c * stride + i] b_c,
/// for i < p (q is overwritten), eight i at a time in registers (stride a multiple of 8, the rows i >= p anything finite).
template <class T>
void pending_dots(const Index* cols, Index n, const T* xs, Index stride, Index p, const T* b, T* q) {
  if constexpr (8 * sizeof(T) > static_cast<std::size_t>(kRegisterBytes)) {
    // Eight T are wider than a register (double without AVX-512): the same lane-wise sums
    // in 8 / kLanes registers.
    using V = typename Register<T>::Vector;
    constexpr int kLanes = Register<T>::kLanes;
    constexpr int kParts = 8 / kLanes;
    for (Index i0 = 0; i0 < p; i0 += 8) {
      V acc[kParts] = {};
      for (Index k = 0; k < n; ++k) {
        const Index c = cols ? cols[k] : k;
        const T b_c = b[c];
        for (int part = 0; part < kParts; ++part) {
          V x;
          __builtin_memcpy(&x, xs + c * stride + i0 + part * kLanes, sizeof(x));
          acc[part] = acc[part] + x * b_c;
        }
      }
      T lanes[8];
      __builtin_memcpy(lanes, acc, sizeof(acc));
      for (Index i = i0; i < min_index(p, i0 + 8); ++i) q[i] = lanes[i - i0];
    }
  } else {
    typedef T Eight __attribute__((vector_size(8 * sizeof(T))));
    for (Index i0 = 0; i0 < p; i0 += 8) {
      Eight acc{};
      for (Index k = 0; k < n; ++k) {
        const Index c = cols ? cols[k] : k;
        Eight x;
        __builtin_memcpy(&x, xs + c * stride + i0, sizeof(x));
        acc = acc + x * b[c];
      }
      T lanes[8];
      __builtin_memcpy(lanes, &acc, sizeof(acc));
      for (Index i = i0; i < min_index(p, i0 + 8); ++i) q[i] = lanes[i - i0];
    }
  }
}

/// z += sum_{i < p} delta_i q_i, i in order (delta_i at deltas + i * ld).
template <class T>
void add_pending_products(const T* deltas, Index ld, Index p, const T* q, T* z) {
  for (Index i = 0; i < p; ++i) {
    const T* d = deltas + i * ld;
    const T q_i = q[i];
    for (Index r = 0; r < ld; ++r) z[r] = z[r] + d[r] * q_i;
  }
}

}  // inline namespace COLEARN_KERNEL_ISA
}  // namespace colearn::collaborative
