// The W_j column passes compiled for AVX-512 (x86-64-v4), for builds whose own target has
// no AVX-512 (the default, portable x86-64-v3). CMake compiles this file alone with
// -march=x86-64-v4; it includes nothing but column_kernels.hpp and the standard library,
// so no inline function of a shared header is emitted here with AVX-512 instructions.
// Nothing in this file runs before column_kernels_build.cpp has checked the CPU.
#include "column_kernel_instances.hpp"

#if !defined(__AVX512F__) || !defined(__AVX512VL__)
#error "column_kernels_avx512.cpp must be compiled for AVX-512 (CMake adds -march=x86-64-v4)"
#endif

namespace colearn::collaborative {

template <class T>
const ColumnKernelTable<T>& avx512_column_kernels_unchecked() {
  static const ColumnKernelTable<T> table = make_column_kernel_table<T>("avx512");
  return table;
}

template const ColumnKernelTable<float>& avx512_column_kernels_unchecked<float>();
template const ColumnKernelTable<double>& avx512_column_kernels_unchecked<double>();

}  // namespace colearn::collaborative
