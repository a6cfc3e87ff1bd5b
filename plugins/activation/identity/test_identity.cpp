// The built identity plugin, loaded through the host's registry.
#include <catch2/catch.hpp>

#include "activation_checks.hpp"
#include "test_plugins.hpp"

using colearn::Activation;
using namespace colearn::test;

TEST_CASE("identity: registered with no parameters", "[activation][identity]") {
  const auto& record = built_plugin(colearn::PluginKind::Activation, "identity");
  CHECK(record.params.empty());
  auto act = make_plugin<Activation>("identity");
  CHECK(act->describe() == "identity");
  CHECK(act->slope_bound() == 1.0);
}

TEST_CASE("identity: known values", "[activation][identity]") {
  auto act = make_plugin<Activation>("identity");
  Eigen::VectorXd z(4), s(4), ds(4);
  z << 0.0, -2.5, 1e300, 3.0;
  act->value(z, s);
  act->derivative(z, s, ds);
  CHECK((s.array() == z.array()).all());
  CHECK((ds.array() == 1.0).all());
}

TEST_CASE("identity: derivative, float/double, aliasing, slope bound, extremes", "[activation][identity]") {
  auto act = make_plugin<Activation>("identity");
  check_activation_contract(*act, sample_points(2000, -6.0, 6.0, 3));
}
