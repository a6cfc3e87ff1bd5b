// The built leaky_relu plugin, loaded through the host's registry.
#include <catch2/catch.hpp>

#include "activation_checks.hpp"
#include "test_plugins.hpp"

using colearn::Activation;
using namespace colearn::test;

TEST_CASE("leaky_relu: parameter slope, default 0.01, range 0 <= slope < 1", "[activation][leaky_relu]") {
  const auto& record = built_plugin(colearn::PluginKind::Activation, "leaky_relu");
  REQUIRE(record.params.size() == 1);
  const colearn::ParamSpec& slope = record.params.front();
  CHECK(slope.name == "slope");
  CHECK(slope.type == colearn::ParamType::Real);
  CHECK(std::get<double>(slope.default_value) == 0.01);
  CHECK(slope.check(colearn::ParamValue(0.0)).empty());
  CHECK(slope.check(colearn::ParamValue(0.5)).empty());
  CHECK_FALSE(slope.check(colearn::ParamValue(1.0)).empty());
  CHECK_FALSE(slope.check(colearn::ParamValue(-0.1)).empty());

  auto by_default = make_plugin<Activation>("leaky_relu");
  CHECK(by_default->describe() == "leaky_relu(slope=0.01)");
  CHECK(by_default->slope_bound() == 1.0);
  auto steeper = make_plugin<Activation>("leaky_relu", {{"slope", 0.2}});
  CHECK(steeper->describe() == "leaky_relu(slope=0.2)");
  CHECK_THROWS_AS(make_plugin<Activation>("leaky_relu", {{"slope", 1.5}}), colearn::ConfigError);
}

TEST_CASE("leaky_relu: known values, derivative 1 at the kink z = 0", "[activation][leaky_relu]") {
  auto act = make_plugin<Activation>("leaky_relu", {{"slope", 0.1}});
  Eigen::VectorXd z(5), s(5), ds(5);
  z << -2.0, -1e-300, 0.0, 3.0, -0.0;
  act->value(z, s);
  act->derivative(z, s, ds);
  CHECK(s(0) == Approx(-0.2).epsilon(1e-15));
  CHECK(s(1) == Approx(-1e-301).epsilon(1e-15));
  CHECK(s(2) == 0.0);
  CHECK(s(3) == 3.0);
  CHECK(ds(0) == Approx(0.1).epsilon(1e-15));
  CHECK(ds(1) == Approx(0.1).epsilon(1e-15));
  CHECK(ds(2) == 1.0);  // documented choice at the kink
  CHECK(ds(3) == 1.0);
  CHECK(ds(4) == 1.0);  // -0.0 >= 0 too

  auto relu = make_plugin<Activation>("leaky_relu", {{"slope", 0.0}});
  relu->value(z, s);
  relu->derivative(z, s, ds);
  CHECK(s(0) == 0.0);
  CHECK(ds(0) == 0.0);  // z decides, since s = 0 on both sides of the kink
  CHECK(ds(3) == 1.0);
}

TEST_CASE("leaky_relu: derivative, float/double, aliasing, slope bound, extremes", "[activation][leaky_relu]") {
  for (double slope : {0.0, 0.01, 0.3, 0.99}) {
    auto act = make_plugin<Activation>("leaky_relu", {{"slope", slope}});
    // The kink at 0 is not differentiable: keep the samples 1e-3 away from it.
    check_activation_contract(*act, sample_points(2000, -6.0, 6.0, 4, 1e-3));
  }
}
