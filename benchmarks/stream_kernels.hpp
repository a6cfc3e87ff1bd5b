// The two streams collab_bench measures its bound with, as vector loops of the width of the
// including file's instruction set: compiled by collab_bench.cpp (the build's) and by
// stream_kernels_avx512.cpp (AVX-512). Like the learner's column_kernels.hpp it includes
// nothing with inline functions the two compilations would share, and it names its
// functions per instruction set.
#pragma once

#include <cstddef>

#if defined(__AVX512F__)
#define COLEARN_STREAM_ISA stream_avx512
#define COLEARN_STREAM_BYTES 64
#elif defined(__AVX__)
#define COLEARN_STREAM_ISA stream_avx
#define COLEARN_STREAM_BYTES 32
#else
#define COLEARN_STREAM_ISA stream_baseline
#define COLEARN_STREAM_BYTES 16
#endif

namespace colearn::bench {

/// Independent FMA chains in fma_chains: enough to hide the FMA latency on any x86-64 of
/// today.
constexpr int kFmaChains = 24;

inline namespace COLEARN_STREAM_ISA {

/// p[i] = p[i] * a + b over n values (p on a cache line, n a multiple of 64 bytes' worth).
template <class T>
void stream_update(T* p, std::size_t n, T a, T b) {
  typedef T V __attribute__((vector_size(COLEARN_STREAM_BYTES)));
  constexpr std::size_t kLanes = COLEARN_STREAM_BYTES / sizeof(T);
  for (std::size_t i = 0; i < n; i += kLanes) {
    V v;
    __builtin_memcpy(&v, p + i, sizeof(V));
    v = v * a + b;
    __builtin_memcpy(p + i, &v, sizeof(V));
  }
}

/// The sum of p[0..n) in 8 vector chains (so that the loads, not the adds, set the pace).
template <class T>
T stream_read(const T* p, std::size_t n) {
  typedef T V __attribute__((vector_size(COLEARN_STREAM_BYTES)));
  constexpr std::size_t kLanes = COLEARN_STREAM_BYTES / sizeof(T);
  V acc[8] = {};
  std::size_t i = 0;
  for (; i + 8 * kLanes <= n; i += 8 * kLanes)
    for (int j = 0; j < 8; ++j) {
      V v;
      __builtin_memcpy(&v, p + i + j * kLanes, sizeof(V));
      acc[j] += v;
    }
  for (; i < n; ++i) acc[0][0] += p[i];
  T sum = 0;
  for (int j = 0; j < 8; ++j)
    for (std::size_t l = 0; l < kLanes; ++l) sum += acc[j][l];
  return sum;
}

/// `rounds` x kFmaChains independent vector FMAs: returns a value that depends on all of
/// them. Timed by the caller, it gives this instruction set's peak FMA rate.
template <class T>
T fma_chains(long rounds, T seed) {
  typedef T V __attribute__((vector_size(COLEARN_STREAM_BYTES)));
  V acc[kFmaChains];
  for (int j = 0; j < kFmaChains; ++j) acc[j] = V{} + seed * static_cast<T>(j + 1);
  const V a = V{} + static_cast<T>(0.999999), b = V{} + static_cast<T>(1e-7);
  for (long i = 0; i < rounds; ++i)
#pragma GCC unroll 24
    for (int j = 0; j < kFmaChains; ++j) acc[j] = acc[j] * a + b;
  T sum = 0;
  for (int j = 0; j < kFmaChains; ++j) sum += acc[j][0];
  return sum;
}

/// Lanes of T per vector of this instruction set.
template <class T>
constexpr long vector_lanes() {
  return COLEARN_STREAM_BYTES / static_cast<long>(sizeof(T));
}

}  // inline namespace COLEARN_STREAM_ISA
}  // namespace colearn::bench
