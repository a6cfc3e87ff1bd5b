// The SDK's shared helpers: portable draws with known values, enum parsing that refuses
// unknown text, the weight-initialisation limits.
#include <cmath>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include "colearn/enum_names.hpp"
#include "colearn/random.hpp"
#include "colearn/weight_init.hpp"

namespace {
enum class Colour { Red, Green };
const colearn::EnumNames<Colour> kColours{{"red", Colour::Red}, {"green", Colour::Green}};
}  // namespace

TEST_CASE("uniform01 and uniform_symmetric: 53-bit draws in their ranges, 2u - 1 exactly", "[sdk][random]") {
  std::mt19937_64 a(7), b(7), c(7);
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t raw = c();
    const double u = colearn::uniform01(a);
    CHECK(u == static_cast<double>(raw >> 11) * 0x1.0p-53);  // the documented formula, bit for bit
    REQUIRE((u >= 0.0 && u < 1.0));
    const double s = colearn::uniform_symmetric(b);
    CHECK(s == 2.0 * u - 1.0);
    REQUIRE((s >= -1.0 && s < 1.0));
  }
}

TEST_CASE("NormalDraw: reproducible, reseeding restarts it, moments of a standard normal", "[sdk][random]") {
  colearn::NormalDraw x(3), y(3);
  double sum = 0.0, sum_sq = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = x();
    REQUIRE(v == y());
    sum += v;
    sum_sq += v * v;
  }
  CHECK(sum / n == Approx(0.0).margin(0.01));
  CHECK(sum_sq / n == Approx(1.0).epsilon(0.01));
  y.seed(3);
  colearn::NormalDraw z(3);
  CHECK(y() == z());
}

TEST_CASE("shuffle_in_place gives a permutation, mix_seed decorrelates neighbours", "[sdk][random]") {
  std::vector<std::size_t> order{0, 1, 2, 3, 4, 5, 6, 7};
  std::mt19937_64 rng(colearn::mix_seed(1));
  colearn::shuffle_in_place(order, rng);
  CHECK(std::set<std::size_t>(order.begin(), order.end()).size() == 8);
  CHECK(colearn::mix_seed(1) != colearn::mix_seed(2));
}

TEST_CASE("EnumNames: names in order, parse refuses unknown text naming the parameter", "[sdk][enum]") {
  CHECK(kColours.names() == std::vector<std::string>{"red", "green"});
  CHECK(kColours.parse("colour", "green") == Colour::Green);
  CHECK(std::string(kColours.name(Colour::Red)) == "red");
  try {
    kColours.parse("colour", "blue");
    FAIL("no error for an unknown name");
  } catch (const colearn::ConfigError& e) {
    CHECK(e.param() == "colour");
    CHECK(e.expected() == "one of red, green (got 'blue')");
  }
}

TEST_CASE("weight_init_limit: the schemes' published limits", "[sdk][init]") {
  using colearn::WeightInit;
  CHECK(colearn::weight_init_limit(WeightInit::Glorot, 784, 150) == std::sqrt(6.0 / 934.0));
  CHECK(colearn::weight_init_limit(WeightInit::GlorotSigmoid, 784, 150) == 4.0 * std::sqrt(6.0 / 934.0));
  CHECK(colearn::weight_init_limit(WeightInit::UniformFanIn, 784, 150) == 1.0 / std::sqrt(784.0));
  CHECK(colearn::weight_init_names().parse("init", "uniform_fan_in") == WeightInit::UniformFanIn);
  CHECK_THROWS_AS(colearn::weight_init_names().parse("init", "xavier"), colearn::ConfigError);
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const double w = colearn::uniform_weight(rng, 0.5);
    REQUIRE((w >= -0.5 && w < 0.5));
  }
}
