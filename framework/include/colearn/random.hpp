// colearn SDK: portable, bit-for-bit reproducible random draws.
//
// std::uniform_real_distribution, std::normal_distribution and std::shuffle are
// implementation-defined: the same seed gives other numbers on another standard library.
// Every random stream in colearn is a std::mt19937_64 (whose output the standard fixes)
// with the transforms below, written out here once for the host and every plugin.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace colearn {

/// SplitMix64 finaliser: decorrelates a user seed into a generator seed, so that streams
/// seeded from the same number (the shuffle, a learner's initial weights) differ.
inline std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Uniform in [0, 1): the top 53 bits of one draw, times 2^-53 (exact: every value is a
/// multiple of 2^-53).
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Uniform in [-1, 1): 2 uniform01 - 1 (exact as well).
inline double uniform_symmetric(std::mt19937_64& rng) { return 2.0 * uniform01(rng) - 1.0; }

/// Uniform integer in [0, bound), bound > 0: Lemire's multiply-shift with rejection
/// (unbiased); one or more draws of `rng`.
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

/// Fisher-Yates shuffle of `order` in place, last position first (allocates nothing).
inline void shuffle_in_place(std::vector<std::size_t>& order, std::mt19937_64& rng) {
  for (std::size_t i = order.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(bounded_draw(rng, i));
    std::swap(order[i - 1], order[j]);
  }
}

/// Standard normal draws: Box-Muller on two uniform01 draws, cos branch first, the sin
/// branch kept for the next call. Its whole state is the engine, the spare and its flag.
class NormalDraw {
 public:
  NormalDraw() = default;
  explicit NormalDraw(std::uint64_t seed) { this->seed(seed); }

  /// Restarts the stream (the spare is dropped).
  void seed(std::uint64_t s) {
    engine_.seed(s);
    has_spare_ = false;
  }

  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    constexpr double kTwoPi = 6.28318530717958647692;
    const double u1 = 1.0 - uniform01(engine_);  // (0, 1]: the log is finite
    const double u2 = uniform01(engine_);
    const double radius = std::sqrt(-2.0 * std::log(u1));
    spare_ = radius * std::sin(kTwoPi * u2);
    has_spare_ = true;
    return radius * std::cos(kTwoPi * u2);
  }

  /// The whole state, for a checkpoint: the engine, and the second draw of the last pair
  /// when it has not been handed out yet. restore() continues the same stream.
  const std::mt19937_64& engine() const { return engine_; }
  bool has_spare() const { return has_spare_; }
  double spare() const { return spare_; }
  void restore(const std::mt19937_64& engine, bool has_spare, double spare) {
    engine_ = engine;
    has_spare_ = has_spare;
    spare_ = spare;
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace colearn
