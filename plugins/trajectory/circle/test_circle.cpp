// The circle plugin through the host's loader: the velocity is the derivative of the
// position in every plane, the start and centre are where the parameters put them (also
// from joint angles by the plant's forward kinematics), and sizes that do not fit the
// plant are refused naming the parameter.
#include <catch2/catch.hpp>

#include "finite_difference.hpp"
#include "test_plugins.hpp"

using colearn::test::make_plugin;

namespace {
std::vector<double> centre_list() { return {0.1, -0.2, 0.3}; }
const std::vector<double> kGuess{0.0, -1.2, 1.5};

colearn::host::PluginPtr<colearn::Plant> three_joint_arm() {
  return make_plugin<colearn::Plant>("ur5e", {{"active_joints", std::vector<std::int64_t>{0, 1, 2}}});
}
}  // namespace

TEST_CASE("circle: the velocity is the derivative of the position, in every plane", "[trajectory][circle]") {
  auto plant = three_joint_arm();
  const Eigen::Vector3d centre(0.1, -0.2, 0.3);
  for (const char* plane : {"xy", "yz", "xz"}) {
    INFO(plane);
    auto circle = make_plugin<colearn::Trajectory>(
        "circle", {{"centre", centre_list()}, {"ik_guess_q", kGuess}, {"radius", 0.05}, {"period", 4.0}, {"plane", std::string(plane)}});
    circle->setup(*plant);
    Eigen::VectorXd p(3), v(3);
    circle->at(0.0, p, v);
    // Starts at centre + R u, u the plane's first axis.
    const int u = std::string(plane) == "yz" ? 1 : 0;
    Eigen::Vector3d start = centre;
    start(u) += 0.05;
    CHECK((p - start).norm() < 1e-15);
    for (double t : {0.0, 0.7, 2.9}) {
      const Eigen::VectorXd time = Eigen::VectorXd::Constant(1, t);
      auto position = [&](const Eigen::VectorXd& tt, Eigen::VectorXd& out) {
        Eigen::VectorXd pp(3), vv(3);
        circle->at(tt(0), pp, vv);
        out = pp;
      };
      circle->at(t, p, v);
      CHECK((p - centre).norm() == Approx(0.05));
      const auto report = colearn::test::check_jacobian(position, time, Eigen::MatrixXd(v));
      COLEARN_CHECK_FD(report);
    }
    // One period later it is back.
    Eigen::VectorXd later(3);
    circle->at(4.0, later, v);
    CHECK((later - start).norm() < 1e-12);
    Eigen::VectorXd guess(3);
    circle->start_guess(guess);
    CHECK(guess == Eigen::Map<const Eigen::VectorXd>(kGuess.data(), 3));
  }
}

TEST_CASE("circle: centre_from_q is the forward kinematics of the joint angles", "[trajectory][circle]") {
  auto plant = three_joint_arm();
  auto circle = make_plugin<colearn::Trajectory>("circle", {{"centre_from_q", kGuess}});
  circle->setup(*plant);
  Eigen::VectorXd x(3), p(3), v(3);
  Eigen::MatrixXd jacobian(3, 3);
  plant->kinematics(Eigen::Map<const Eigen::VectorXd>(kGuess.data(), 3), x, jacobian);
  circle->at(0.0, p, v);
  // Default radius 0.1 m in the default plane xz: the start is 0.1 m along x from the centre.
  CHECK((p - x - Eigen::Vector3d(0.1, 0.0, 0.0)).norm() < 1e-15);
  CHECK_THAT(circle->describe(), Catch::Contains("radius 0.1 m, period 10 s, plane xz"));
  Eigen::VectorXd guess(3);
  circle->start_guess(guess);  // ik_guess_q defaults to centre_from_q
  CHECK(guess == Eigen::Map<const Eigen::VectorXd>(kGuess.data(), 3));
}

TEST_CASE("circle: parameters that do not fit are refused naming the parameter", "[trajectory][circle]") {
  auto plant = three_joint_arm();
  auto param_of = [&](const std::map<std::string, colearn::ParamValue>& given) -> std::string {
    try {
      auto circle = make_plugin<colearn::Trajectory>("circle", given);
      circle->setup(*plant);
    } catch (const colearn::ConfigError& e) {
      return e.param() + ": " + e.expected();
    }
    return "accepted";
  };
  CHECK_THAT(param_of({}), Catch::Contains("exactly one of centre"));
  CHECK_THAT(param_of({{"centre", centre_list()}, {"centre_from_q", kGuess}}), Catch::Contains("exactly one of centre"));
  CHECK_THAT(param_of({{"centre", centre_list()}}), Catch::StartsWith("ik_guess_q:"));
  CHECK_THAT(param_of({{"centre", std::vector<double>{0.1, 0.2}}, {"ik_guess_q", kGuess}}),
             Catch::StartsWith("centre: a list of 3 numbers"));
  CHECK_THAT(param_of({{"centre_from_q", std::vector<double>{0.0, -1.2}}}),
             Catch::StartsWith("centre_from_q: a list of 3 numbers (one per active joint), got 2"));
  CHECK_THAT(param_of({{"centre", centre_list()}, {"ik_guess_q", std::vector<double>{0.0}}}),
             Catch::StartsWith("ik_guess_q: a list of 3 numbers"));
  CHECK(param_of({{"centre_from_q", kGuess}}) == "accepted");
}
