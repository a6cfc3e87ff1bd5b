// The W_j column passes as a table of functions, one table per instruction set, chosen
// once when the engine is built (a call per pass, never per element). On x86-64 the
// plugin carries the passes twice, for the build's instruction set and for AVX-512, and
// `simd: auto` takes the AVX-512 ones where the CPU has them. The passes are lane-wise
// (column_kernels.hpp), so both give the same numbers bit for bit (tested); AVX-512 is
// faster where the CPU executes 512-bit FMAs at full width (docs/PERFORMANCE.md).
#pragma once

#include <cstddef>

namespace colearn::collaborative {

template <class T>
struct ColumnKernelTable {
  using Index = std::ptrdiff_t;
  /// columns_pass (column_kernels.hpp): W's columns cols[0..n) get delta a_c added (update),
  /// then z += W b_c (forward).
  using Pass = void (*)(T* W, Index ld, const Index* cols, Index n, const T* delta, const T* a, T* z, const T* b);
  /// rank_columns_pass: the p pending updates of update: deferred, then (forward) z += W b_c.
  using RankPass = void (*)(T* W, Index ld, const Index* cols, Index n, const T* deltas, Index p, const T* xs,
                            Index stride, T* z, const T* b);
  const char* isa = "";  // "avx512", "avx2" or "baseline": what the table was compiled for
  Pass update_forward = nullptr;
  Pass update = nullptr;
  Pass forward = nullptr;
  RankPass rank_update_forward = nullptr;
  RankPass rank_update = nullptr;
};

/// The passes compiled for the build's own instruction set (COLEARN_ARCH).
template <class T>
const ColumnKernelTable<T>& build_column_kernels();

/// The AVX-512 passes, or nullptr where the plugin was built without them (not x86-64, or
/// a build that targets AVX-512 already) or this CPU (and OS) cannot run them.
template <class T>
const ColumnKernelTable<T>* avx512_column_kernels();

/// `simd: auto`: the AVX-512 passes where they run, else the build's.
template <class T>
const ColumnKernelTable<T>& widest_column_kernels() {
  const ColumnKernelTable<T>* wide = avx512_column_kernels<T>();
  return wide ? *wide : build_column_kernels<T>();
}

}  // namespace colearn::collaborative
