// The saturated_resolved_rate plugin through the host's loader: below the limit it is
// resolved_rate, bit for bit; above, the command is scaled as a whole to the limit (same
// direction), and the feedback error is taken against the velocity actually asked for.
#include <catch2/catch.hpp>

#include "test_plugins.hpp"

using colearn::test::make_plugin;

namespace {
struct Step {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(3), x{3}, x_d{3}, x_dot_d{3};
  Eigen::MatrixXd jacobian{3, 3};
  Step() {
    x << 0.40, 0.10, 0.30;
    x_d << 0.45, 0.05, 0.30;  // 7 cm off: a large command
    x_dot_d << 0.0, 0.02, -0.06;
    jacobian << 0.3, -0.1, 0.05, 0.2, 0.4, -0.1, 0.0, 0.1, 0.5;
  }
  colearn::ControlInput input() const { return colearn::ControlInput(0.0, q, x, x_d, x_dot_d, jacobian); }
};
}  // namespace

TEST_CASE("saturated_resolved_rate: resolved_rate below the limit, scaled to it above", "[controller][saturated]") {
  const Step s;
  Eigen::VectorXd free(3), limited(3), q_dot(3), eps(3), eps_free(3);
  auto plain = make_plugin<colearn::Controller>("resolved_rate");
  plain->setup({3, 3, 0.01});
  plain->command(s.input(), free);
  REQUIRE(free.cwiseAbs().maxCoeff() > 0.2);

  auto loose = make_plugin<colearn::Controller>("saturated_resolved_rate", {{"max_joint_speed", 10.0}});
  loose->setup({3, 3, 0.01});
  loose->reset();
  loose->command(s.input(), q_dot);
  CHECK(q_dot == free);
  const Eigen::VectorXd measured = s.jacobian * q_dot + Eigen::Vector3d(0.001, 0.0, -0.001);
  plain->feedback_error(s.input(), measured, eps_free);
  loose->feedback_error(s.input(), measured, eps);
  CHECK(eps == eps_free);

  auto tight = make_plugin<colearn::Controller>("saturated_resolved_rate", {{"max_joint_speed", 0.2}});
  tight->setup({3, 3, 0.01});
  tight->command(s.input(), limited);
  CHECK(limited.cwiseAbs().maxCoeff() == Approx(0.2));
  const double scale = limited.norm() / free.norm();
  CHECK((limited - scale * free).norm() < 1e-14);  // same direction

  auto exact = make_plugin<colearn::Controller>("saturated_resolved_rate", {{"max_joint_speed", 0.2}, {"damping", 0.0}});
  exact->setup({3, 3, 0.01});
  exact->command(s.input(), limited);
  // Moving exactly as commanded (the scaled velocity) leaves no feedback error.
  exact->feedback_error(s.input(), s.jacobian * limited, eps);
  CHECK(eps.norm() < 1e-14);
  CHECK_THAT(tight->describe(), Catch::Contains("max joint speed 0.2 rad/s"));
}
