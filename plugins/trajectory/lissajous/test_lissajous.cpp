// The lissajous plugin through the host's loader: the default is a figure eight through
// its centre, the velocity is the derivative of the position, the curve repeats after a
// period and stays inside its amplitudes.
#include <cmath>

#include <catch2/catch.hpp>

#include "finite_difference.hpp"
#include "test_plugins.hpp"

using colearn::test::make_plugin;

namespace {
const std::vector<double> kQ{0.0, -1.2, 1.5};
}

TEST_CASE("lissajous: a figure eight through the centre, velocity = derivative of position", "[trajectory][lissajous]") {
  auto plant = make_plugin<colearn::Plant>("ur5e", {{"active_joints", std::vector<std::int64_t>{0, 1, 2}}});
  auto eight = make_plugin<colearn::Trajectory>("lissajous", {{"centre_from_q", kQ}, {"plane", std::string("yz")}});
  eight->setup(*plant);
  Eigen::VectorXd centre(3), p(3), v(3);
  Eigen::MatrixXd jacobian(3, 3);
  plant->kinematics(Eigen::Map<const Eigen::VectorXd>(kQ.data(), 3), centre, jacobian);
  const double period = 20.0;  // default
  // It starts at the centre and crosses it again half a period later, the other way along u.
  eight->at(0.0, p, v);
  CHECK((p - centre).norm() < 1e-15);
  const double start_speed_u = v(1);
  eight->at(period / 2, p, v);
  CHECK((p - centre).norm() < 1e-12);
  CHECK(v(1) == Approx(-start_speed_u));
  CHECK(v(0) == 0.0);  // nothing moves along x in the yz plane
  double widest_u = 0.0, widest_v = 0.0;
  for (int k = 0; k <= 400; ++k) {
    const double t = period * k / 400.0;
    eight->at(t, p, v);
    widest_u = std::max(widest_u, std::abs(p(1) - centre(1)));
    widest_v = std::max(widest_v, std::abs(p(2) - centre(2)));
  }
  CHECK(widest_u == Approx(0.1).epsilon(1e-3));   // amplitude_u
  CHECK(widest_v == Approx(0.05).epsilon(1e-3));  // amplitude_v
  for (double t : {0.3, 4.1, 13.7}) {
    const Eigen::VectorXd time = Eigen::VectorXd::Constant(1, t);
    auto position = [&](const Eigen::VectorXd& tt, Eigen::VectorXd& out) {
      Eigen::VectorXd pp(3), vv(3);
      eight->at(tt(0), pp, vv);
      out = pp;
    };
    eight->at(t, p, v);
    const auto report = colearn::test::check_jacobian(position, time, Eigen::MatrixXd(v));
    COLEARN_CHECK_FD(report);
  }
  Eigen::VectorXd after(3), again(3);
  eight->at(3.3, p, v);
  eight->at(3.3 + period, after, again);
  CHECK((after - p).norm() < 1e-12);
}

TEST_CASE("lissajous: a curve with no amplitude is refused", "[trajectory][lissajous]") {
  try {
    make_plugin<colearn::Trajectory>("lissajous", {{"centre_from_q", kQ}, {"amplitude_u", 0.0}, {"amplitude_v", 0.0}});
    FAIL("expected a ConfigError");
  } catch (const colearn::ConfigError& e) {
    CHECK(e.param() == "amplitude_u");
  }
}
