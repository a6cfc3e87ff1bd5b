// collab_bench's streams compiled for AVX-512 (CMake adds -march=x86-64-v4 to this file
// alone); collab_bench calls them only where the learner's AVX-512 passes run
// (colearn::collaborative::avx512_column_kernels, which checks the CPU).
#include "stream_kernels.hpp"

#if !defined(__AVX512F__)
#error "stream_kernels_avx512.cpp must be compiled for AVX-512 (CMake adds -march=x86-64-v4)"
#endif

namespace colearn::bench {

void stream_update_avx512(float* p, std::size_t n, float a, float b) { stream_update(p, n, a, b); }
void stream_update_avx512(double* p, std::size_t n, double a, double b) { stream_update(p, n, a, b); }
float stream_read_avx512(const float* p, std::size_t n) { return stream_read(p, n); }
double stream_read_avx512(const double* p, std::size_t n) { return stream_read(p, n); }
float fma_chains_avx512(long rounds, float seed) { return fma_chains(rounds, seed); }
double fma_chains_avx512(long rounds, double seed) { return fma_chains(rounds, seed); }

}  // namespace colearn::bench
