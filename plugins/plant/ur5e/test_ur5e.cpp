// The ur5e plant through the built plugin: kinematics at known poses and against finite
// differences, latency, noise, velocity and joint limits, and refusals of bad settings.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "colearn/checkpoint.hpp"
#include "colearn/random.hpp"
#include "finite_difference.hpp"
#include "test_plugins.hpp"
#include "ur5e_kinematics.hpp"

using colearn::ParamValue;
using colearn::Plant;
using colearn::PlantMeasurement;
using colearn::test::make_plugin;

namespace {

using Given = std::map<std::string, ParamValue>;

PlantMeasurement sized(const Plant& plant) { return PlantMeasurement(plant.info()); }

const Given all_joints{{"active_joints", std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}}};

}  // namespace

TEST_CASE("ur5e: flange position at q = 0 is the DH sum worked by hand", "[ur5e]") {
  // At q = 0 the links lie along base x (a2 + a3), the wrist offsets d4, d6 point along -y
  // (alpha1 = pi/2 turns z), and d1 - d5 is the height.
  auto plant = make_plugin<Plant>("ur5e", all_joints);
  Eigen::VectorXd x(3);
  Eigen::MatrixXd jacobian(3, 6);
  plant->kinematics(Eigen::VectorXd::Zero(6), x, jacobian);
  CHECK(x(0) == Approx(-0.425 - 0.3922).margin(1e-12));
  CHECK(x(1) == Approx(-(0.1333 + 0.0996)).margin(1e-12));
  CHECK(x(2) == Approx(0.1625 - 0.0997).margin(1e-12));
  // Joint 0 turns about base z: its column is z x x = (-y, x, 0).
  CHECK(jacobian(0, 0) == Approx(-x(1)).margin(1e-12));
  CHECK(jacobian(1, 0) == Approx(x(0)).margin(1e-12));
  CHECK(jacobian(2, 0) == Approx(0.0).margin(1e-12));
  // Joint 5 turns the flange about its own axis: the flange origin does not move.
  CHECK(jacobian.col(5).norm() == Approx(0.0).margin(1e-12));
}

TEST_CASE("ur5e: turning the base turns the flange about z", "[ur5e]") {
  auto plant = make_plugin<Plant>("ur5e", all_joints);
  Eigen::VectorXd q(6), x0(3), x1(3);
  Eigen::MatrixXd jacobian(3, 6);
  q << 0.0, -1.2, 1.4, -0.7, -1.57, 0.3;
  plant->kinematics(q, x0, jacobian);
  const double turn = 0.8;
  q(0) += turn;
  plant->kinematics(q, x1, jacobian);
  CHECK(x1(0) == Approx(std::cos(turn) * x0(0) - std::sin(turn) * x0(1)).margin(1e-12));
  CHECK(x1(1) == Approx(std::sin(turn) * x0(0) + std::cos(turn) * x0(1)).margin(1e-12));
  CHECK(x1(2) == Approx(x0(2)).margin(1e-12));
}

TEST_CASE("ur5e: Jacobian matches central differences of FK at several poses", "[ur5e]") {
  auto plant = make_plugin<Plant>("ur5e", all_joints);
  std::mt19937_64 engine(7);
  for (int pose = 0; pose < 8; ++pose) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q(i) = -3.0 + 6.0 * colearn::uniform01(engine);
    Eigen::VectorXd x(3);
    Eigen::MatrixXd jacobian(3, 6);
    plant->kinematics(q, x, jacobian);
    auto fk = [&](const Eigen::VectorXd& qq, Eigen::VectorXd& y) {
      Eigen::MatrixXd unused(3, 6);
      plant->kinematics(qq, y, unused);
    };
    const auto report = colearn::test::check_jacobian(fk, q, jacobian);
    COLEARN_CHECK_FD(report);
  }
}

TEST_CASE("ur5e: the free kinematics functions agree with each other and the plugin", "[ur5e]") {
  const auto dh = colearn::ur5e::ur5e_dh();
  colearn::ur5e::JointVector q;
  q << 0.3, -1.1, 1.2, -0.4, 0.9, -2.0;
  Eigen::Vector3d x_only, x_with;
  colearn::ur5e::PositionJacobian jacobian;
  colearn::ur5e::flange_position(dh, q, x_only);
  colearn::ur5e::flange_position_jacobian(dh, q, x_with, jacobian);
  CHECK((x_only - x_with).norm() < 1e-15);
  auto plant = make_plugin<Plant>("ur5e", all_joints);
  Eigen::VectorXd x(3);
  Eigen::MatrixXd plugin_jacobian(3, 6);
  plant->kinematics(q, x, plugin_jacobian);
  CHECK((x - x_with).norm() < 1e-15);
  CHECK((plugin_jacobian - jacobian).norm() < 1e-15);
}

TEST_CASE("ur5e: active joints select Jacobian columns, the others stay at hold", "[ur5e]") {
  Given given{{"active_joints", std::vector<std::int64_t>{1, 2, 4}},
              {"hold", std::vector<double>{0.2, -1.0, 1.0, -1.0, -1.5, 0.1}}};
  auto plant = make_plugin<Plant>("ur5e", given);
  auto full = make_plugin<Plant>("ur5e", all_joints);
  Eigen::VectorXd q_active(3), q_full(6), x(3), x_full(3);
  q_active << -0.9, 1.3, -1.2;
  q_full << 0.2, -0.9, 1.3, -1.0, -1.2, 0.1;
  Eigen::MatrixXd jacobian(3, 3), jacobian_full(3, 6);
  plant->kinematics(q_active, x, jacobian);
  full->kinematics(q_full, x_full, jacobian_full);
  CHECK((x - x_full).norm() < 1e-15);
  CHECK((jacobian.col(0) - jacobian_full.col(1)).norm() < 1e-15);
  CHECK((jacobian.col(1) - jacobian_full.col(2)).norm() < 1e-15);
  CHECK((jacobian.col(2) - jacobian_full.col(4)).norm() < 1e-15);
  const auto info = plant->info();
  CHECK(info.joints == 3);
  CHECK(info.task_dim == 3);
  CHECK(info.joint_names == std::vector<std::string>{"shoulder_lift", "elbow", "wrist_2"});
}

TEST_CASE("ur5e: integration q += q_dot dt and both x_dot readings", "[ur5e]") {
  for (const std::string source : {"difference", "jacobian"}) {
    auto plant = make_plugin<Plant>("ur5e", {{"x_dot_from", source}, {"sample_period", 0.02}});
    Eigen::VectorXd q0(3), cmd(3), x_before(3), x_after(3);
    q0 << 0.1, -1.2, 1.5;
    cmd << 0.3, -0.2, 0.5;
    plant->reset(q0, 1);
    PlantMeasurement m = sized(*plant);
    plant->measure(m);
    CHECK((m.q - q0).norm() == 0.0);
    CHECK(m.q_dot.norm() == 0.0);
    CHECK(m.x_dot.norm() == 0.0);
    Eigen::MatrixXd jacobian(3, 3);
    plant->kinematics(q0, x_before, jacobian);
    plant->apply(cmd);
    plant->measure(m);
    CHECK((m.q - (q0 + 0.02 * cmd)).norm() < 1e-15);
    CHECK((m.q_dot - cmd).norm() == 0.0);
    Eigen::MatrixXd unused(3, 3);
    plant->kinematics(m.q, x_after, unused);
    CHECK((m.x - x_after).norm() < 1e-15);
    if (source == "difference") {
      CHECK((m.x_dot - (x_after - x_before) / 0.02).norm() < 1e-12);
    } else {
      CHECK((m.x_dot - jacobian * cmd).norm() < 1e-12);
    }
    // The two readings differ by O(dt) only: the path is curved.
    CHECK((m.x_dot - jacobian * cmd).norm() < 0.02 * cmd.squaredNorm() * 2.0);
  }
}

TEST_CASE("ur5e: latency delays commands by whole periods", "[ur5e]") {
  auto plant = make_plugin<Plant>("ur5e", {{"latency_steps", std::int64_t{2}}});
  Eigen::VectorXd q0(3);
  q0 << 0.0, -1.2, 1.5;
  plant->reset(q0, 1);
  PlantMeasurement m = sized(*plant);
  const std::vector<double> commands{0.1, 0.2, 0.3, 0.4, 0.5};
  std::vector<double> applied;
  for (double c : commands) {
    plant->apply(Eigen::VectorXd::Constant(3, c));
    plant->measure(m);
    applied.push_back(m.q_dot(0));
  }
  CHECK(applied == std::vector<double>{0.0, 0.0, 0.1, 0.2, 0.3});
  // reset() empties the queue.
  plant->reset(q0, 1);
  plant->apply(Eigen::VectorXd::Constant(3, 9.0));
  plant->measure(m);
  CHECK(m.q_dot.norm() == 0.0);
}

TEST_CASE("ur5e: a saved state continues the same periods bit for bit in another plant", "[ur5e][state]") {
  // Two active joints: 2 + 3 normal draws a period, so a state saved between periods
  // holds a pending Box-Muller spare every other period; latency 2 fills the queue.
  const Given settings{{"active_joints", std::vector<std::int64_t>{1, 2}}, {"latency_steps", std::int64_t{2}},
                       {"noise_q", 0.01}, {"noise_x_dot", 0.002}};
  auto plant = make_plugin<Plant>("ur5e", settings);
  REQUIRE(plant->has_state());
  Eigen::VectorXd q0(2), command(2);
  q0 << -1.2, 1.5;
  plant->reset(q0, 7);
  PlantMeasurement m = sized(*plant), resumed_m = sized(*plant);
  const auto command_at = [&](int k) {
    command << 0.1 * std::sin(0.3 * k), -0.05 * std::cos(0.2 * k);
    return command;
  };
  for (int k = 0; k < 5; ++k) plant->apply(command_at(k));
  colearn::CheckpointWriter out("plant");
  plant->save_state(out);
  const colearn::CheckpointReader state(out.bytes(), "mem");
  auto resumed = make_plugin<Plant>("ur5e", settings);
  resumed->reset(Eigen::VectorXd::Zero(2), 99);  // load_state overrides whatever reset() set
  resumed->load_state(state);
  plant->measure(m);
  resumed->measure(resumed_m);
  CHECK(resumed_m.q == m.q);
  CHECK(resumed_m.x_dot == m.x_dot);
  for (int k = 5; k < 40; ++k) {
    plant->apply(command_at(k));
    resumed->apply(command_at(k));
    plant->measure(m);
    resumed->measure(resumed_m);
    REQUIRE(resumed_m.q == m.q);
    REQUIRE(resumed_m.q_dot == m.q_dot);
    REQUIRE(resumed_m.x == m.x);
    REQUIRE(resumed_m.x_dot == m.x_dot);
  }
  // Another latency or other joints: refused, naming the checkpoint.
  auto other = make_plugin<Plant>("ur5e", {{"active_joints", std::vector<std::int64_t>{1, 2}}});
  CHECK_THROWS_WITH(other->load_state(state), Catch::Contains("mem") && Catch::Contains("latency_steps 2"));
  auto three = make_plugin<Plant>("ur5e", {{"latency_steps", std::int64_t{2}}});
  CHECK_THROWS_WITH(three->load_state(state), Catch::Contains("active_joints"));
}

TEST_CASE("ur5e: measurement noise is seeded, zero-mean, with the configured std", "[ur5e]") {
  const double noise_q = 0.01, noise_x_dot = 0.002;
  auto plant = make_plugin<Plant>("ur5e", {{"noise_q", noise_q}, {"noise_x_dot", noise_x_dot}});
  Eigen::VectorXd q0(3);
  q0 << 0.0, -1.2, 1.5;
  auto record = [&](std::uint64_t seed) {
    plant->reset(q0, seed);
    PlantMeasurement m = sized(*plant);
    std::vector<double> q_errors, x_dot_errors;
    for (int k = 0; k < 20000; ++k) {
      plant->apply(Eigen::VectorXd::Zero(3));  // at rest: true x_dot = 0, q = q0
      plant->measure(m);
      for (int j = 0; j < 3; ++j) q_errors.push_back(m.q(j) - q0(j));
      for (int i = 0; i < 3; ++i) x_dot_errors.push_back(m.x_dot(i));
    }
    return std::make_pair(q_errors, x_dot_errors);
  };
  auto stats = [](const std::vector<double>& v) {
    double mean = 0.0, square = 0.0;
    for (double e : v) mean += e;
    mean /= static_cast<double>(v.size());
    for (double e : v) square += (e - mean) * (e - mean);
    return std::make_pair(mean, std::sqrt(square / static_cast<double>(v.size() - 1)));
  };
  const auto first = record(5);
  const auto [q_mean, q_std] = stats(first.first);
  const auto [v_mean, v_std] = stats(first.second);
  // 60000 draws: the std of the sample std is ~0.3 %, of the mean ~0.4 % of sigma.
  CHECK(q_std == Approx(noise_q).epsilon(0.02));
  CHECK(std::abs(q_mean) < 0.02 * noise_q);
  CHECK(v_std == Approx(noise_x_dot).epsilon(0.02));
  CHECK(std::abs(v_mean) < 0.02 * noise_x_dot);
  CHECK(record(5) == first);         // same seed: the same numbers, bit for bit
  CHECK(record(6).first != first.first);  // another seed: another stream
}

TEST_CASE("ur5e: velocity limits clip each joint's command", "[ur5e]") {
  SECTION("one value for every joint") {
    auto plant = make_plugin<Plant>("ur5e", {{"velocity_limit", std::vector<double>{1.0}}});
    Eigen::VectorXd q0(3), cmd(3);
    q0 << 0.0, -1.2, 1.5;
    cmd << 5.0, -0.5, -3.0;
    plant->reset(q0, 1);
    plant->apply(cmd);
    PlantMeasurement m = sized(*plant);
    plant->measure(m);
    CHECK(m.q_dot(0) == 1.0);
    CHECK(m.q_dot(1) == -0.5);
    CHECK(m.q_dot(2) == -1.0);
    CHECK(m.q(0) == Approx(0.01).margin(1e-15));
  }
  SECTION("one per joint, 0 meaning none") {
    auto plant = make_plugin<Plant>("ur5e", {{"velocity_limit", std::vector<double>{0.0, 0.2, 0.0}}});
    Eigen::VectorXd q0(3), cmd(3);
    q0 << 0.0, -1.2, 1.5;
    cmd << 5.0, -0.5, -3.0;
    plant->reset(q0, 1);
    plant->apply(cmd);
    PlantMeasurement m = sized(*plant);
    plant->measure(m);
    CHECK(m.q_dot(0) == 5.0);
    CHECK(m.q_dot(1) == -0.2);
    CHECK(m.q_dot(2) == -3.0);
  }
}

TEST_CASE("ur5e: motion stops at a joint limit and q_dot reports what happened", "[ur5e]") {
  Given given{{"joint_limits.upper", std::vector<double>{0.105, 6.0, 6.0, 6.0, 6.0, 6.0}}};
  auto plant = make_plugin<Plant>("ur5e", given);
  Eigen::VectorXd q0(3);
  q0 << 0.0, -1.2, 1.5;
  plant->reset(q0, 1);
  PlantMeasurement m = sized(*plant);
  Eigen::VectorXd cmd(3);
  cmd << 1.0, 0.0, 0.0;
  for (int k = 0; k < 10; ++k) plant->apply(cmd);  // 10 x 0.01 rad = 0.1
  plant->measure(m);
  CHECK(m.q(0) == Approx(0.1).margin(1e-12));
  CHECK(m.q_dot(0) == 1.0);
  plant->apply(cmd);  // reaches 0.105 halfway through the period
  plant->measure(m);
  CHECK(m.q(0) == 0.105);
  CHECK(m.q_dot(0) == Approx(0.5).margin(1e-9));
  plant->apply(cmd);  // sits on the limit
  plant->measure(m);
  CHECK(m.q(0) == 0.105);
  CHECK(m.q_dot(0) == 0.0);
  CHECK(m.x_dot.norm() == 0.0);
  cmd(0) = -1.0;  // leaving the limit is allowed
  plant->apply(cmd);
  plant->measure(m);
  CHECK(m.q(0) == Approx(0.095).margin(1e-12));
  // A start outside the limits is refused with the joint and the limits.
  q0(0) = 0.2;
  CHECK_THROWS_WITH(plant->reset(q0, 1), Catch::Contains("joint 0 (shoulder_pan)") && Catch::Contains("outside"));
}

TEST_CASE("ur5e: bad settings are refused naming the parameter", "[ur5e]") {
  auto refuses = [](const Given& given, const std::string& param, const std::string& words) {
    try {
      make_plugin<Plant>("ur5e", given);
      FAIL("accepted " << param);
    } catch (const colearn::ConfigError& e) {
      CHECK(e.param() == param);
      CHECK_THAT(e.what(), Catch::Contains(words));
    }
  };
  refuses({{"active_joints", std::vector<std::int64_t>{0, 0, 2}}}, "active_joints", "listed twice");
  refuses({{"active_joints", std::vector<std::int64_t>{0, 6}}}, "active_joints", "[0, 5]");
  refuses({{"active_joints", std::vector<std::int64_t>{}}}, "active_joints", "non-empty");
  refuses({{"hold", std::vector<double>{0, 0, 0, 0, 0}}}, "hold", "6 joint angles, got 5");
  refuses({{"velocity_limit", std::vector<double>{1.0, 2.0}}}, "velocity_limit", "one per active joint (3)");
  refuses({{"velocity_limit", std::vector<double>{-1.0}}}, "velocity_limit", "[0, inf)");
  refuses({{"sample_period", 0.0}}, "sample_period", "(0, inf)");
  refuses({{"latency_steps", std::int64_t{-1}}}, "latency_steps", "integer");
  refuses({{"noise_q", -0.1}}, "noise_q", "[0, inf)");
  refuses({{"x_dot_from", std::string("guess")}}, "x_dot_from", "difference, jacobian");
  refuses({{"hold", std::vector<double>{0.5, 0.5, 0.5, 0.5, 0.5, 0.5}},
           {"joint_limits.lower", std::vector<double>{0, 0, 0, 0, 0, 0}},
           {"joint_limits.upper", std::vector<double>{1, 1, 0, 1, 1, 1}}},
          "joint_limits.upper", "joint 2");
  refuses({{"joint_limits.upper", std::vector<double>{6, -1.6, 6, 6, 6, 6}}}, "hold", "joint 1");
}

TEST_CASE("ur5e: wrongly sized buffers are refused, not written past", "[ur5e]") {
  auto plant = make_plugin<Plant>("ur5e");
  PlantMeasurement m = sized(*plant);
  m.q.resize(2);
  CHECK_THROWS_WITH(plant->measure(m), Catch::Contains("expected 3, got 2"));
  CHECK_THROWS_WITH(plant->apply(Eigen::VectorXd::Zero(6)), Catch::Contains("expected 3, got 6"));
  Eigen::VectorXd x(3);
  Eigen::MatrixXd jacobian(3, 6);
  CHECK_THROWS_WITH(plant->kinematics(Eigen::VectorXd::Zero(3), x, jacobian), Catch::Contains("3 x 3, got 3 x 6"));
}
