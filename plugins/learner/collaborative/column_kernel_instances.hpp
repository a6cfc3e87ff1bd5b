// Fills a ColumnKernelTable with the passes of column_kernels.hpp as compiled in the
// including file (one per instruction set: column_kernels_build.cpp, column_kernels_avx512.cpp).
#pragma once

#include "column_kernel_table.hpp"
#include "column_kernels.hpp"

namespace colearn::collaborative {
inline namespace COLEARN_KERNEL_ISA {

template <class T>
ColumnKernelTable<T> make_column_kernel_table(const char* isa) {
  ColumnKernelTable<T> table;
  table.isa = isa;
  table.update_forward = &columns_pass<T, true, true>;
  table.update = &columns_pass<T, true, false>;
  table.forward = &columns_pass<T, false, true>;
  table.rank_update_forward = &rank_columns_pass<T, true>;
  table.rank_update = &rank_columns_pass<T, false>;
  return table;
}

}  // inline namespace COLEARN_KERNEL_ISA
}  // namespace colearn::collaborative
