// The W_j column passes of the build's own instruction set, and the choice between them
// and the AVX-512 ones (column_kernel_table.hpp).
#include "column_kernel_instances.hpp"

namespace colearn::collaborative {

#if defined(COLEARN_AVX512_KERNELS)
template <class T>
const ColumnKernelTable<T>& avx512_column_kernels_unchecked();  // column_kernels_avx512.cpp
#endif

namespace {
#if defined(__AVX512F__)
constexpr const char* kBuildIsa = "avx512";
#elif defined(__AVX2__)
constexpr const char* kBuildIsa = "avx2";
#elif defined(__AVX__)
constexpr const char* kBuildIsa = "avx";
#else
constexpr const char* kBuildIsa = "baseline";
#endif

#if defined(COLEARN_AVX512_KERNELS)
/// What x86-64-v4 code needs: AVX-512 F, VL, BW, DQ and CD (and AVX2, FMA below them).
/// libgcc's check includes the OS's support for the zmm state (XCR0).
bool cpu_runs_avx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#endif
}  // namespace

template <class T>
const ColumnKernelTable<T>& build_column_kernels() {
  static const ColumnKernelTable<T> table = make_column_kernel_table<T>(kBuildIsa);
  return table;
}

template <class T>
const ColumnKernelTable<T>* avx512_column_kernels() {
#if defined(COLEARN_AVX512_KERNELS)
  static const bool runs = cpu_runs_avx512();
  return runs ? &avx512_column_kernels_unchecked<T>() : nullptr;
#else
  return nullptr;
#endif
}

template const ColumnKernelTable<float>& build_column_kernels<float>();
template const ColumnKernelTable<double>& build_column_kernels<double>();
template const ColumnKernelTable<float>* avx512_column_kernels<float>();
template const ColumnKernelTable<double>* avx512_column_kernels<double>();

}  // namespace colearn::collaborative
