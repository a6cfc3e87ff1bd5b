// Portable, bit-for-bit reproducible randomness for the host's loops. std::shuffle and
// std::uniform_int_distribution are implementation-defined and differ across standard
// libraries; these are defined here exactly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace colearn::host::run {

/// SplitMix64 finaliser: decorrelates a user seed into a generator seed, so the shuffle
/// stream differs from a learner's weight-init stream seeded with the same number.
inline std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Uniform integer in [0, bound), bound > 0: Lemire's multiply-shift with rejection
/// (unbiased), one or more 64-bit draws of `rng`.
inline std::uint64_t bounded_draw(std::mt19937_64& rng, std::uint64_t bound) {
  unsigned __int128 product = static_cast<unsigned __int128>(rng()) * bound;
  std::uint64_t low = static_cast<std::uint64_t>(product);
  if (low < bound) {
    const std::uint64_t threshold = (0 - bound) % bound;  // 2^64 mod bound
    while (low < threshold) {
      product = static_cast<unsigned __int128>(rng()) * bound;
      low = static_cast<std::uint64_t>(product);
    }
  }
  return static_cast<std::uint64_t>(product >> 64);
}

/// Fisher-Yates shuffle of `order` in place (allocates nothing).
inline void shuffle_in_place(std::vector<std::size_t>& order, std::mt19937_64& rng) {
  for (std::size_t i = order.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(bounded_draw(rng, i));
    std::swap(order[i - 1], order[j]);
  }
}

}  // namespace colearn::host::run
