#!/bin/sh
# The plugin carries AVX-512 code that runs only after a CPU check (column_kernel_table.hpp).
# Any other function with an AVX-512 instruction would crash a CPU without it, and that can
# happen silently: an inline function shared with column_kernels_avx512.cpp, compiled there
# with AVX-512, may be the copy the linker keeps. This check disassembles the plugin and
# fails if an instruction that only AVX-512 has (a zmm, a mask register, an embedded
# broadcast, x/ymm16-31) appears outside the isa_avx512 namespace.
# Usage: check_avx512_confined.sh OBJDUMP LIBRARY
set -eu
objdump=$1
library=$2
"$objdump" -d -C --no-show-raw-insn "$library" | awk '
  /^[0-9a-f]+ <.*>:$/ { fn = $0; next }
  /zmm|%k[1-7]|\{1to|[xy]mm(1[6-9]|2[0-9]|3[01])/ {
    if (fn ~ /isa_avx512/) inside[fn] = 1; else outside[fn] = 1
  }
  END {
    n_in = 0; for (f in inside) n_in++
    n_out = 0; for (f in outside) { print "AVX-512 outside isa_avx512: " f; n_out++ }
    if (n_in == 0) { print "no AVX-512 code in isa_avx512: the check sees nothing"; exit 1 }
    if (n_out == 0) printf "%d functions with AVX-512 instructions, all in isa_avx512\n", n_in
    exit n_out > 0
  }'
