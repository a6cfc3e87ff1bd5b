// The built sigmoid plugin, loaded through the host's registry.
#include <catch2/catch.hpp>

#include "activation_checks.hpp"
#include "test_plugins.hpp"

using colearn::Activation;
using namespace colearn::test;

TEST_CASE("sigmoid: registered with no parameters", "[activation][sigmoid]") {
  const auto& record = built_plugin(colearn::PluginKind::Activation, "sigmoid");
  CHECK(record.params.empty());
  auto act = make_plugin<Activation>("sigmoid");
  CHECK(act->describe() == "sigmoid");
  CHECK(act->slope_bound() == 0.25);
}

TEST_CASE("sigmoid: known values, with full precision in the lower tail", "[activation][sigmoid]") {
  auto act = make_plugin<Activation>("sigmoid");
  Eigen::VectorXd z(6), s(6), ds(6);
  z << 0.0, 2.0, -2.0, -30.0, 40.0, -745.0;
  act->value(z, s);
  act->derivative(z, s, ds);
  CHECK(s(0) == 0.5);
  CHECK(s(1) == Approx(0.8807970779778823).epsilon(1e-15));
  CHECK(s(2) == Approx(0.11920292202211755).epsilon(1e-15));
  // 1/(1+e^30): a tanh-based form would only get a few digits right here.
  CHECK(s(3) == Approx(9.357622968839299e-14).epsilon(1e-14));
  CHECK(s(4) == 1.0);
  CHECK(s(5) >= 0.0);
  CHECK(s(5) < 1e-300);
  CHECK(ds(0) == 0.25);
  CHECK(ds(1) == Approx(0.10499358540350662).epsilon(1e-14));
  CHECK(ds(3) == Approx(9.357622968838423e-14).epsilon(1e-14));

  Eigen::VectorXf zf = z.cast<float>(), sf(6);
  act->value(zf, sf);
  CHECK(sf(0) == 0.5f);
  CHECK(sf(3) == Approx(9.357622968839299e-14).epsilon(1e-5));
}

TEST_CASE("sigmoid: derivative, float/double, aliasing, slope bound, extremes", "[activation][sigmoid]") {
  auto act = make_plugin<Activation>("sigmoid");
  check_activation_contract(*act, sample_points(2000, -12.0, 12.0, 1));
}
