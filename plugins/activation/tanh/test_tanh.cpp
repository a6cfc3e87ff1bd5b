// The built tanh plugin, loaded through the host's registry.
#include <catch2/catch.hpp>

#include "activation_checks.hpp"
#include "test_plugins.hpp"

using colearn::Activation;
using namespace colearn::test;

TEST_CASE("tanh: registered with no parameters", "[activation][tanh]") {
  const auto& record = built_plugin(colearn::PluginKind::Activation, "tanh");
  CHECK(record.params.empty());
  auto act = make_plugin<Activation>("tanh");
  CHECK(act->describe() == "tanh");
  CHECK(act->slope_bound() == 1.0);
}

TEST_CASE("tanh: known values", "[activation][tanh]") {
  auto act = make_plugin<Activation>("tanh");
  Eigen::VectorXd z(5), s(5), ds(5);
  z << 0.0, 0.5, -3.0, 40.0, -40.0;
  act->value(z, s);
  act->derivative(z, s, ds);
  CHECK(s(0) == 0.0);
  CHECK(s(1) == Approx(0.46211715726000974).epsilon(1e-15));
  CHECK(s(2) == Approx(-0.9950547536867305).epsilon(1e-15));
  CHECK(s(3) == 1.0);
  CHECK(s(4) == -1.0);
  CHECK(ds(0) == 1.0);
  CHECK(ds(1) == Approx(0.7864477329659274).epsilon(1e-14));
  CHECK(ds(3) == 0.0);
}

TEST_CASE("tanh: derivative, float/double, aliasing, slope bound, extremes", "[activation][tanh]") {
  auto act = make_plugin<Activation>("tanh");
  check_activation_contract(*act, sample_points(2000, -6.0, 6.0, 2));
}
