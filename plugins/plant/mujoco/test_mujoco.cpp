// The mujoco plant through the built plugin (and its loop and delay functions directly):
// the UR5e model's kinematics against the ur5e kinematic plant, the servo (hold against
// gravity, velocity following, the speedj ramp, the reaction cycle, velocity, torque and
// range limits), latency, noise, the identified loop delay and its stability limit, the
// per-period signals, a saved state continued bit for bit, no allocation per period, and
// refusals of bad settings and bad models naming the parameter.
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <catch2/catch.hpp>

#include "allocation_counter.hpp"
#include "colearn/checkpoint.hpp"
#include "colearn/plant.hpp"
#include "colearn/plant_signals.hpp"
#include "colearn/random.hpp"
#include "finite_difference.hpp"
#include "loop_delay.hpp"
#include "mujoco_arm.hpp"
#include "test_plugins.hpp"
#include "ur5e_kinematics.hpp"

using colearn::ParamValue;
using colearn::Plant;
using colearn::PlantMeasurement;
using colearn::PlantSignals;
using colearn::test::make_plugin;
using Eigen::VectorXd;

namespace {

using Given = std::map<std::string, ParamValue>;
namespace mp = colearn::mujoco_plant;

const std::string kModel = COLEARN_TEST_BUILD_DIR "/share/colearn/models/ur5e.xml";
const Given all_joints{{"active_joints", std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}}};
const std::vector<double> kHold{0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0};  // the robot studies' pose

Given with(Given given, const Given& more) {
  for (const auto& [k, v] : more) given[k] = v;
  return given;
}

PlantMeasurement sized(const Plant& plant) { return PlantMeasurement(plant.info()); }

std::string shipped_model_text() {
  std::ifstream in(kModel);
  std::stringstream text;
  text << in.rdbuf();
  REQUIRE(!text.str().empty());
  return text.str();
}

/// The shipped model with `from` replaced by `to` (every occurrence, at least one).
std::string model_variant(const colearn::test::TempDir& tmp, const std::string& name,
                          const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = shipped_model_text();
  for (const auto& [from, to] : edits) {
    std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    for (; at != std::string::npos; at = text.find(from, at + to.size())) text.replace(at, from.size(), to);
  }
  return tmp.write(name, text);
}

/// No damping, no friction: the servo's model then is the arm's.
std::string frictionless(const colearn::test::TempDir& tmp) {
  return model_variant(tmp, "frictionless.xml",
                       {{"damping=\"2\" frictionloss=\"2\"", "damping=\"0\" frictionloss=\"0\""},
                        {"damping=\"0.5\" frictionloss=\"0.5\"", "damping=\"0\" frictionloss=\"0\""}});
}

VectorXd hold_active(std::initializer_list<int> joints) {
  VectorXd q(static_cast<Eigen::Index>(joints.size()));
  Eigen::Index a = 0;
  for (int j : joints) q(a++) = kHold[static_cast<std::size_t>(j)];
  return q;
}

}  // namespace

TEST_CASE("mujoco: the UR5e model's site FK and Jacobian equal the ur5e plant's to 1e-9 over random poses",
          "[mujoco][kinematics]") {
  auto dynamic = make_plugin<Plant>("mujoco", all_joints);
  auto kinematic = make_plugin<Plant>("ur5e", all_joints);
  std::mt19937_64 engine(11);
  double worst_x = 0.0, worst_j = 0.0;
  for (int pose = 0; pose < 500; ++pose) {
    VectorXd q(6), x(3), x_ref(3);
    for (int i = 0; i < 6; ++i) q(i) = colearn::uniform_symmetric(engine) * 6.283185307179586;
    Eigen::MatrixXd jacobian(3, 6), jacobian_ref(3, 6);
    dynamic->kinematics(q, x, jacobian);
    kinematic->kinematics(q, x_ref, jacobian_ref);
    worst_x = std::max(worst_x, (x - x_ref).cwiseAbs().maxCoeff());
    worst_j = std::max(worst_j, (jacobian - jacobian_ref).cwiseAbs().maxCoeff());
  }
  INFO("largest differences: x " << worst_x << " m, J " << worst_j << " m/rad");
  CHECK(worst_x < 1e-9);
  CHECK(worst_j < 1e-9);
  // And the DH sum by hand at q = 0 (plugins/plant/ur5e/README.md).
  VectorXd x(3);
  Eigen::MatrixXd jacobian(3, 6);
  dynamic->kinematics(VectorXd::Zero(6), x, jacobian);
  CHECK(x(0) == Approx(-0.425 - 0.3922).margin(1e-12));
  CHECK(x(1) == Approx(-(0.1333 + 0.0996)).margin(1e-12));
  CHECK(x(2) == Approx(0.1625 - 0.0997).margin(1e-12));
}

TEST_CASE("mujoco: the Jacobian matches central differences, active joints select columns, the rest stay at hold",
          "[mujoco][kinematics]") {
  auto plant = make_plugin<Plant>("mujoco", {{"active_joints", std::vector<std::int64_t>{1, 2, 4}},
                                             {"hold", std::vector<double>{0.2, -1.0, 1.0, -1.0, -1.5, 0.1}}});
  auto full = make_plugin<Plant>("mujoco", all_joints);
  VectorXd q(3), q_full(6), x(3), x_full(3);
  q << -0.9, 1.3, -1.2;
  q_full << 0.2, -0.9, 1.3, -1.0, -1.2, 0.1;
  Eigen::MatrixXd jacobian(3, 3), jacobian_full(3, 6);
  plant->kinematics(q, x, jacobian);
  full->kinematics(q_full, x_full, jacobian_full);
  CHECK((x - x_full).norm() < 1e-15);
  CHECK((jacobian.col(0) - jacobian_full.col(1)).norm() < 1e-15);
  CHECK((jacobian.col(1) - jacobian_full.col(2)).norm() < 1e-15);
  CHECK((jacobian.col(2) - jacobian_full.col(4)).norm() < 1e-15);
  const auto fk = [&](const VectorXd& qq, VectorXd& y) {
    Eigen::MatrixXd unused(3, 3);
    plant->kinematics(qq, y, unused);
  };
  COLEARN_CHECK_FD(colearn::test::check_jacobian(fk, q, jacobian));
  const auto info = plant->info();
  CHECK(info.joints == 3);
  CHECK(info.task_dim == 3);
  CHECK(info.joint_names == std::vector<std::string>{"shoulder_lift_joint", "elbow_joint", "wrist_2_joint"});
}

TEST_CASE("mujoco: at rest the servo holds the arm against gravity", "[mujoco][servo]") {
  auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}});
  const VectorXd q0 = hold_active({0, 1, 2});
  plant->reset(q0, 1);
  PlantMeasurement m = sized(*plant);
  const auto& signals = dynamic_cast<const PlantSignals&>(*plant);
  VectorXd values(static_cast<Eigen::Index>(signals.signal_names().size()));
  for (int k = 0; k < 200; ++k) plant->apply(VectorXd::Zero(3));
  plant->measure(m);
  signals.signals(values);
  CHECK((m.q - q0).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(m.q_dot.cwiseAbs().maxCoeff() < 1e-9);
  CHECK(m.x_dot.norm() < 1e-9);
  // The torques are gravity's at this pose: shoulder lift and elbow carry the arm.
  CHECK(std::abs(values(1)) < 1e-6);  // tau0: the base turns about the vertical
  CHECK(values(3) == Approx(-34.41).margin(0.01));
  CHECK(values(5) == Approx(-19.44).margin(0.01));
  CHECK(values(6) == 0.0);  // ramp_limited
  CHECK(values(7) == 0.0);  // torque_limited
}

TEST_CASE("mujoco: without damping and friction the joints move at the ramped reference", "[mujoco][servo]") {
  colearn::test::TempDir tmp;
  const std::string model = frictionless(tmp);
  SECTION("a step the ramp passes at once: the command acts from the servo's reaction cycle on") {
    auto plant = make_plugin<Plant>("mujoco", {{"model", model}, {"hold", kHold}, {"velocity_from", std::string("simulation")}});
    plant->reset(hold_active({0, 1, 2}), 1);
    PlantMeasurement m = sized(*plant), difference_m = sized(*plant);
    VectorXd command(3);
    command << 0.02, -0.012, 0.008;  // within the ramp's 10 rad/s^2 x 2 ms
    plant->apply(command);
    plant->measure(m);
    CHECK((m.q_dot - command).cwiseAbs().maxCoeff() < 1e-9);  // at the period's end
    Eigen::MatrixXd jacobian(3, 3);
    VectorXd x(3);
    plant->kinematics(m.q, x, jacobian);
    CHECK((m.x - x).norm() < 1e-12);
    CHECK((m.x_dot - jacobian * m.q_dot).norm() < 1e-9);  // velocity_from: simulation is J(q) q_dot
    // Averaged over the period: the first of its 5 servo periods still had the old target.
    auto difference = make_plugin<Plant>("mujoco", {{"model", model}, {"hold", kHold}});
    difference->reset(hold_active({0, 1, 2}), 1);
    difference->apply(command);
    difference->measure(difference_m);
    CHECK((difference_m.q_dot - 0.8 * command).cwiseAbs().maxCoeff() < 1e-9);
    difference->apply(command);
    difference->measure(difference_m);
    CHECK((difference_m.q_dot - command).cwiseAbs().maxCoeff() < 1e-9);
  }
  SECTION("speedj's ramp: the leading axis at the acceleration limit, the others in proportion") {
    auto plant = make_plugin<Plant>("mujoco", {{"model", model},
                                               {"hold", kHold},
                                               {"velocity_from", std::string("simulation")},
                                               {"servo.acceleration", 1.0},
                                               {"servo.reaction_cycles", std::int64_t{0}}});
    plant->reset(hold_active({0, 1, 2}), 1);
    PlantMeasurement m = sized(*plant);
    VectorXd command(3);
    command << 0.1, -0.05, 0.0;
    const auto& signals = dynamic_cast<const PlantSignals&>(*plant);
    VectorXd values(8);
    for (int k = 1; k <= 12; ++k) {
      plant->apply(command);
      plant->measure(m);
      signals.signals(values);
      const double lead = std::min(0.1, 0.01 * k);  // 1 rad/s^2 over 0.01 s periods
      INFO("period " << k);
      CHECK(m.q_dot(0) == Approx(lead).margin(1e-9));
      CHECK(m.q_dot(1) == Approx(-0.5 * lead).margin(1e-9));
      CHECK(std::abs(m.q_dot(2)) < 1e-9);
      if (k != 10) CHECK(values(6) == (k < 10 ? 1.0 : 0.0));  // the ramp limited every servo period until it arrived
    }
  }
}

TEST_CASE("mujoco: a constant command is followed on the arm with friction", "[mujoco][servo]") {
  auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}});
  plant->reset(hold_active({0, 1, 2}), 1);
  PlantMeasurement m = sized(*plant);
  VectorXd command(3);
  command << 0.1, 0.05, -0.08;
  for (int k = 0; k < 100; ++k) plant->apply(command);
  plant->measure(m);
  // The PI loop rejects the uncompensated damping and friction, to 0.1 % of the command
  // while the arm's inertia and gravity change along the way.
  CHECK((m.q_dot - command).cwiseAbs().maxCoeff() < 1e-4);
  Eigen::MatrixXd jacobian(3, 3);
  VectorXd x(3);
  plant->kinematics(m.q, x, jacobian);
  // x is the site of the whole simulated arm: the held wrist joints, pushed by the
  // moving links, sit off `hold` by a few 1e-5 rad, which kinematics() (at hold) ignores.
  CHECK((m.x - x).norm() < 1e-4);
  // The mean over the period is J q_dot to O(dt) on the curved path.
  CHECK((m.x_dot - jacobian * m.q_dot).norm() < 0.01 * command.squaredNorm() * 2.0);
}

TEST_CASE("mujoco: latency delays commands by whole periods", "[mujoco]") {
  colearn::test::TempDir tmp;  // no friction: from rest, dry friction would hold a small command back
  auto plant = make_plugin<Plant>("mujoco", {{"model", frictionless(tmp)}, {"hold", kHold}, {"latency_steps", std::int64_t{2}}});
  plant->reset(hold_active({0, 1, 2}), 1);
  PlantMeasurement m = sized(*plant);
  std::vector<double> seen;
  for (double c : {0.01, 0.02, 0.03, 0.03, 0.03}) {  // steps the ramp passes at once
    plant->apply(VectorXd::Constant(3, c));
    plant->measure(m);
    seen.push_back(m.q_dot(0));
  }
  CHECK(std::abs(seen[0]) < 1e-9);
  CHECK(std::abs(seen[1]) < 1e-9);
  CHECK(seen[2] == Approx(0.8 * 0.01).margin(1e-9));  // the command of period 0, from the reaction cycle on
  CHECK(seen[3] == Approx(0.2 * 0.01 + 0.8 * 0.02).margin(1e-9));
  plant->reset(hold_active({0, 1, 2}), 1);  // reset() empties the queue
  plant->apply(VectorXd::Constant(3, 0.5));
  plant->measure(m);
  CHECK(m.q_dot.cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("mujoco: velocity, torque and range limits", "[mujoco][servo]") {
  SECTION("the command is clipped to the velocity limit") {
    auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}, {"servo.velocity_limit", std::vector<double>{0.2, 0.0, 0.1}}});
    plant->reset(hold_active({0, 1, 2}), 1);
    PlantMeasurement m = sized(*plant);
    VectorXd command(3);
    command << 1.0, 0.3, -1.0;
    for (int k = 0; k < 60; ++k) plant->apply(command);
    plant->measure(m);
    CHECK(m.q_dot(0) == Approx(0.2).margin(1e-4));
    CHECK(m.q_dot(1) == Approx(0.3).margin(1e-4));
    CHECK(m.q_dot(2) == Approx(-0.1).margin(1e-4));
  }
  SECTION("the torque limit clips the servo, and the joint lags its ramp") {
    // The base joint carries no gravity; speeding it to 1 rad/s at 10 rad/s^2 takes about
    // 18.6 N m (M00 = 1.86 kg m^2) plus friction: with 15 N m the servo saturates.
    auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}, {"servo.torque_limit", std::vector<double>{15, 150, 150, 28, 28, 28}}});
    auto free = make_plugin<Plant>("mujoco", {{"hold", kHold}});
    plant->reset(hold_active({0, 1, 2}), 1);
    free->reset(hold_active({0, 1, 2}), 1);
    PlantMeasurement m = sized(*plant), free_m = sized(*plant);
    const auto& signals = dynamic_cast<const PlantSignals&>(*plant);
    VectorXd values(8), command(3);
    command << 1.0, 0.0, 0.0;
    plant->apply(command);
    free->apply(command);
    plant->measure(m);
    free->measure(free_m);
    signals.signals(values);
    CHECK(values(7) == 0.8);                                 // torque_limited after the reaction cycle
    CHECK(values(1) == Approx(0.8 * 15.0).margin(1e-9));     // tau0: nothing, then at the limit
    CHECK(m.q_dot(0) < free_m.q_dot(0) - 1e-3);              // slower than the unclipped servo
    for (int k = 0; k < 50; ++k) plant->apply(command);
    plant->measure(m);
    signals.signals(values);
    CHECK(m.q_dot(0) == Approx(1.0).margin(1e-4));           // it gets there
    CHECK(values(7) == 0.0);
  }
  SECTION("the reference stops at the joint's range (the elbow's +-pi)") {
    std::vector<double> hold = kHold;
    hold[2] = 3.0;
    auto plant = make_plugin<Plant>("mujoco", {{"hold", hold}});
    VectorXd q0(3);
    q0 << 0.0, -1.2, 3.0;
    plant->reset(q0, 1);
    PlantMeasurement m = sized(*plant);
    VectorXd command(3);
    command << 0.0, 0.0, 1.0;
    for (int k = 0; k < 60; ++k) plant->apply(command);
    plant->measure(m);
    CHECK(m.q(2) < 3.141592653589793 + 2e-3);
    CHECK(m.q(2) > 3.1);
    CHECK(std::abs(m.q_dot(2)) < 0.05);
  }
  SECTION("a non-finite command is taken as 0") {
    auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}});
    plant->reset(hold_active({0, 1, 2}), 1);
    PlantMeasurement m = sized(*plant);
    VectorXd command = VectorXd::Constant(3, std::nan(""));
    for (int k = 0; k < 5; ++k) plant->apply(command);
    plant->measure(m);
    CHECK(m.q_dot.cwiseAbs().maxCoeff() < 1e-9);
    CHECK(m.q.allFinite());
  }
  SECTION("a start outside the model's range is refused naming the joint") {
    auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}});
    VectorXd q0(3);
    q0 << 0.0, -1.2, 3.5;
    CHECK_THROWS_WITH(plant->reset(q0, 1), Catch::Contains("joint 2 (elbow_joint)") && Catch::Contains("outside"));
  }
}

TEST_CASE("mujoco: q*(h) is 2 cos(d pi/(2d+1)) for whole delays and the exact limit of a two-period response",
          "[mujoco][delay]") {
  for (int d = 0; d <= 5; ++d) {
    VectorXd h = VectorXd::Zero(d + 1);
    h(d) = 1.0;
    INFO("d = " << d);
    CHECK(mp::response_stability_limit(h) == Approx(mp::delay_stability_limit(d)).margin(1e-7));
    CHECK(mp::equivalent_delay(mp::delay_stability_limit(d)) == Approx(d).margin(1e-7));
  }
  CHECK(mp::delay_stability_limit(1.0) == Approx(1.0).margin(1e-15));
  CHECK(mp::equivalent_delay(2.5) == 0.0);  // above the paper's limit: no delay to speak of
  // h = (1 - theta, theta): z_{k+1} = (1 - q (1 - theta)) z_k - q theta z_{k-1}, stable
  // (Jury) for q < min(2 / (1 - 2 theta), 1 / theta) when theta < 1/2.
  for (double theta : {0.05, 0.2, 0.25, 0.4}) {
    VectorXd h(2);
    h << 1.0 - theta, theta;
    INFO("theta = " << theta);
    CHECK(mp::response_stability_limit(h) == Approx(std::min(2.0 / (1.0 - 2.0 * theta), 1.0 / theta)).margin(1e-6));
  }
  // The Schur-Cohn test agrees with the eigenvalues, on whole, two-period and random responses.
  std::mt19937_64 engine(5);
  VectorXd work;
  int agreed = 0, tested = 0;
  for (int trial = 0; trial < 200; ++trial) {
    VectorXd h(1 + trial % 7);
    for (Eigen::Index i = 0; i < h.size(); ++i) h(i) = colearn::uniform01(engine) - (i > 0 ? 0.2 : 0.0);
    h /= h.sum();
    for (double q = 0.05; q < 4.0; q += 0.1) {
      const double radius = mp::spectral_radius(h, q);
      if (std::abs(radius - 1.0) < 1e-9) continue;  // on the circle: either answer is rounding
      ++tested;
      agreed += mp::schur_stable(h, q, work) == (radius < 1.0);
    }
  }
  CHECK(agreed == tested);
  // The spectral radius crosses 1 there.
  VectorXd late(3);
  late << 0.0, 0.8, 0.2;
  const double q_star = mp::response_stability_limit(late);
  CHECK(mp::spectral_radius(late, 0.99 * q_star) < 1.0);
  CHECK(mp::spectral_radius(late, 1.01 * q_star) > 1.0);
  CHECK(q_star < 1.0);  // later than one whole period
  CHECK(q_star > mp::delay_stability_limit(2));
}

TEST_CASE("mujoco: the declared loop delay is the identified response's, and rounding it up is conservative",
          "[mujoco][delay]") {
  for (std::int64_t latency : {0, 1, 2}) {
    for (const std::string from : {"difference", "simulation"}) {
      auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}, {"latency_steps", latency}, {"velocity_from", from}});
      const colearn::PlantInfo info = plant->info();
      INFO("latency " << latency << ", velocity_from " << from << ": d_eq = " << info.equivalent_delay_steps);
      CHECK(info.command_latency_steps == latency);
      // The servo reacts within the first of a period's five servo periods: a fraction of a
      // period more than the latency, or (latency 0) a response faster than a whole period.
      CHECK(info.equivalent_delay_steps >= (latency == 0 ? 0.0 : latency - 0.1));
      CHECK(info.equivalent_delay_steps < latency + 0.2);
      const int whole = colearn::whole_loop_delay(info);
      CHECK(whole >= info.equivalent_delay_steps);
      CHECK(whole - info.equivalent_delay_steps < 1.0);
    }
  }
  // Directly: the response sums to 1 and q*(ceil(d_eq)) <= q*(h).
  const mp::Arm arm = mp::load_arm(kModel, "flange");
  mp::LoopSetup setup;
  setup.active = {0, 1, 2};
  setup.latency = 1;
  setup.servo.velocity_limit = VectorXd::Constant(6, 3.14159);
  setup.servo.torque_limit = VectorXd::Constant(6, 150.0);
  setup.servo.acceleration = 10.0;
  setup.servo.kv = 200.0;
  setup.servo.ki = 10000.0;
  const VectorXd hold = Eigen::Map<const VectorXd>(kHold.data(), 6);
  const mp::LoopResponse response = mp::identify_loop_response(arm, setup, hold);
  REQUIRE(response.h.size() == 3);
  for (const VectorXd& h : response.h) {
    // The eigenvalues cross the unit circle at the limit found.
    CHECK(mp::spectral_radius(h, 0.999 * response.q_star[&h - &response.h[0]]) < 1.0);
    CHECK(mp::spectral_radius(h, 1.001 * response.q_star[&h - &response.h[0]]) > 1.0);
    CHECK(h.sum() == Approx(1.0).margin(1e-3));
    CHECK(std::abs(h(0)) < 1e-9);            // one period of latency: nothing in period 0
    CHECK(h(1) == Approx(0.8).margin(0.02));  // four of the five servo periods of period 1
  }
  CHECK(response.equivalent_delay > 1.0);
  CHECK(mp::delay_stability_limit(std::ceil(response.equivalent_delay)) <= response.q_star_min);
  CHECK(response.q_star_min < mp::delay_stability_limit(1.0));  // a whole period would be too optimistic
  // Gains that make the servo unstable are refused with the reason.
  setup.servo.kv = 2000.0;
  CHECK_THROWS_WITH(mp::identify_loop_response(arm, setup, hold), Catch::Contains("servo is unstable"));
}

TEST_CASE("mujoco: the per-period signals", "[mujoco]") {
  auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}});
  const auto* signals = dynamic_cast<const PlantSignals*>(plant.get());
  REQUIRE(signals);
  CHECK(signals->signal_names() == std::vector<std::string>{"q_dot0", "tau0", "q_dot1", "tau1", "q_dot2", "tau2",
                                                            "ramp_limited", "torque_limited"});
  plant->reset(hold_active({0, 1, 2}), 1);
  PlantMeasurement m = sized(*plant);
  VectorXd values(8);
  signals->signals(values);
  CHECK(values.isZero());  // after reset
  VectorXd command(3);
  command << 3.0, 0.0, 0.0;  // far above what 10 rad/s^2 ramps to in a period
  plant->apply(command);
  plant->measure(m);
  signals->signals(values);
  for (Eigen::Index a = 0; a < 3; ++a) CHECK(values(2 * a) == m.q_dot(a));
  CHECK(values(6) == 0.8);  // the ramp limited the four servo periods after the reaction cycle
  VectorXd wrong(7);
  CHECK_THROWS_WITH(signals->signals(wrong), Catch::Contains("expected 8, got 7"));
}

TEST_CASE("mujoco: measurement noise is seeded, zero-mean, with the configured std", "[mujoco]") {
  const double noise_q = 0.01, noise_x_dot = 0.002;
  auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}, {"noise_q", noise_q}, {"noise_x_dot", noise_x_dot}});
  const VectorXd q0 = hold_active({0, 1, 2});
  auto record = [&](std::uint64_t seed) {
    plant->reset(q0, seed);
    PlantMeasurement m = sized(*plant);
    std::vector<double> q_errors, x_dot_errors;
    for (int k = 0; k < 5000; ++k) {
      plant->apply(VectorXd::Zero(3));  // at rest: true x_dot = 0, q = q0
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
  // 15000 draws: the sample std is within ~0.6 % of sigma, the mean within ~0.8 %.
  CHECK(q_std == Approx(noise_q).epsilon(0.03));
  CHECK(std::abs(q_mean) < 0.03 * noise_q);
  CHECK(v_std == Approx(noise_x_dot).epsilon(0.03));
  CHECK(std::abs(v_mean) < 0.03 * noise_x_dot);
  CHECK(record(5) == first);              // same seed: the same numbers, bit for bit
  CHECK(record(6).first != first.first);  // another seed: another stream
}

TEST_CASE("mujoco: a saved state continues the same periods bit for bit in another plant", "[mujoco][state]") {
  // Two active joints: 2 + 3 normal draws a period (a Box-Muller spare pending every other
  // period); latency 2 fills the queue; a chattering command keeps the ramp, the torque
  // limit and the friction constraints busy.
  const Given settings{{"hold", kHold},
                       {"active_joints", std::vector<std::int64_t>{1, 2}},
                       {"latency_steps", std::int64_t{2}},
                       {"noise_q", 0.01},
                       {"noise_x_dot", 0.002},
                       {"servo.acceleration", 2.0}};
  auto plant = make_plugin<Plant>("mujoco", settings);
  REQUIRE(plant->has_state());
  VectorXd q0(2), command(2);
  q0 << -1.2, 1.5;
  plant->reset(q0, 7);
  PlantMeasurement m = sized(*plant), resumed_m = sized(*plant);
  const auto command_at = [&](int k) {
    command << 0.3 * std::sin(0.3 * k) + (k % 2 ? 0.2 : -0.2), -0.05 * std::cos(0.2 * k);
    return command;
  };
  for (int k = 0; k < 25; ++k) plant->apply(command_at(k));
  colearn::CheckpointWriter out("plant");
  plant->save_state(out);
  const colearn::CheckpointReader state(out.bytes(), "mem");
  auto resumed = make_plugin<Plant>("mujoco", settings);
  resumed->reset(VectorXd::Zero(2), 99);  // load_state overrides whatever reset() set
  resumed->load_state(state);
  plant->measure(m);
  resumed->measure(resumed_m);
  CHECK(resumed_m.q == m.q);
  CHECK(resumed_m.x_dot == m.x_dot);
  const auto& signals = dynamic_cast<const PlantSignals&>(*plant);
  const auto& resumed_signals = dynamic_cast<const PlantSignals&>(*resumed);
  VectorXd values(6), resumed_values(6);
  for (int k = 25; k < 80; ++k) {
    plant->apply(command_at(k));
    resumed->apply(command_at(k));
    plant->measure(m);
    resumed->measure(resumed_m);
    signals.signals(values);
    resumed_signals.signals(resumed_values);
    REQUIRE(resumed_m.q == m.q);
    REQUIRE(resumed_m.q_dot == m.q_dot);
    REQUIRE(resumed_m.x == m.x);
    REQUIRE(resumed_m.x_dot == m.x_dot);
    REQUIRE(resumed_values == values);
  }
  // Another latency or other joints: refused, naming the checkpoint.
  auto other = make_plugin<Plant>("mujoco", with(settings, {{"latency_steps", std::int64_t{1}}}));
  CHECK_THROWS_WITH(other->load_state(state), Catch::Contains("mem") && Catch::Contains("latency_steps 2"));
  auto three = make_plugin<Plant>("mujoco", with(settings, {{"active_joints", std::vector<std::int64_t>{0, 1, 2}}}));
  CHECK_THROWS_WITH(three->load_state(state), Catch::Contains("active_joints"));
  auto kinematic = make_plugin<Plant>("ur5e");
  CHECK_THROWS_WITH(kinematic->load_state(state), Catch::Contains("not the state of a ur5e plant"));
}

TEST_CASE("mujoco: apply() and measure() allocate nothing", "[mujoco][allocation]") {
  for (const std::string from : {"difference", "simulation"}) {
    auto plant = make_plugin<Plant>("mujoco", {{"hold", kHold}, {"latency_steps", std::int64_t{1}}, {"noise_q", 1e-4},
                                               {"velocity_from", from}});
    plant->reset(hold_active({0, 1, 2}), 3);
    PlantMeasurement m = sized(*plant);
    const auto& signals = dynamic_cast<const PlantSignals&>(*plant);
    VectorXd values(8), command(3);
    long allocations = 0;
    {
      colearn::test::AllocationCount count;
      for (int k = 0; k < 200; ++k) {
        command << 0.1 * std::sin(0.05 * k), 0.05, (k % 2 ? 0.3 : -0.3);
        plant->apply(command);
        plant->measure(m);
        signals.signals(values);
      }
      allocations = count.stop();
    }
    INFO("velocity_from " << from);
    CHECK(allocations == 0);
  }
}

TEST_CASE("mujoco: a model file of ones own loads (the host has made its path absolute: ParamSpec::as_path)", "[mujoco]") {
  colearn::test::TempDir tmp;
  model_variant(tmp, "arms/my_ur5e.xml", {{"model=\"ur5e_colearn\"", "model=\"my_ur5e\""}});
  auto plant = make_plugin<Plant>("mujoco", {{"model", tmp.file("arms/my_ur5e.xml")}}, colearn::test::test_context(tmp.path().string()));
  CHECK(plant->info().joints == 3);
}

TEST_CASE("mujoco: bad settings and bad models are refused naming the parameter", "[mujoco][refusals]") {
  colearn::test::TempDir tmp;
  auto refuses = [&](const Given& given, const std::string& param, const std::string& words) {
    try {
      make_plugin<Plant>("mujoco", given, colearn::test::test_context(tmp.path().string()));
      FAIL("accepted " << param);
    } catch (const colearn::ConfigError& e) {
      CHECK(e.param() == param);
      CHECK_THAT(e.what(), Catch::Contains(words));
    }
  };
  refuses({{"model", tmp.file("nowhere.xml")}}, "model", "there is no file '" + tmp.file("nowhere.xml") + "'");
  refuses({{"model", std::string("colearn:nowhere.xml")}}, "model", "a model installed with colearn");
  refuses({{"model", std::string("colearn:../x.xml")}}, "model", "colearn:NAME");
  // Newer MJCF that MuJoCo 2.2.2 refuses (the example): MuJoCo's own message.
  const std::string newer = model_variant(tmp, "newer.xml", {{"integrator=\"Euler\"", "integrator=\"implicitfast\""}});
  refuses({{"model", newer}}, "model", "refused '" + newer + "'");
  refuses({{"model", tmp.write("broken.xml", "<mujoco><worldbody><body></mujoco>")}}, "model", "refused");
  const std::string rk4 = model_variant(tmp, "rk4.xml", {{"integrator=\"Euler\"", "integrator=\"RK4\""}});
  refuses({{"model", rk4}}, "model", "asks for RK4");
  const std::string free = tmp.write("free.xml", "<mujoco><worldbody><body><freejoint/><geom size=\"0.1\"/>"
                                                 "<site name=\"flange\"/></body></worldbody></mujoco>");
  refuses({{"model", free}}, "model", "is a free joint");
  refuses({{"model", tmp.write("empty.xml", "<mujoco><worldbody><site name=\"flange\"/></worldbody></mujoco>")}}, "model",
          "has none");
  refuses({{"site", std::string("tool0")}}, "site", "it has: flange");
  refuses({{"active_joints", std::vector<std::int64_t>{0, 6}}}, "active_joints", "0..5: shoulder_pan_joint");
  refuses({{"active_joints", std::vector<std::int64_t>{1, 1}}}, "active_joints", "listed twice");
  refuses({{"active_joints", std::vector<std::int64_t>{}}}, "active_joints", "non-empty");
  refuses({{"hold", std::vector<double>{0, 0, 0}}}, "hold", "6 joint angles");
  refuses({{"hold", std::vector<double>{0, 0, 4.0, 0, 0, 0}}}, "hold", "joint 2 'elbow_joint'");
  refuses({{"servo.rate", 450.0}}, "servo.rate", "divides sample_period");
  refuses({{"servo.rate", 1000.0}}, "servo.rate", "timestep");
  refuses({{"servo.reaction_cycles", std::int64_t{5}}}, "servo.reaction_cycles", "latency_steps");
  refuses({{"servo.velocity_limit", std::vector<double>{1.0, 2.0}}}, "servo.velocity_limit", "one per active joint (3)");
  refuses({{"servo.torque_limit", std::vector<double>{1.0, 2.0}}}, "servo.torque_limit", "one per joint of the model");
  refuses({{"servo.kv", -1.0}}, "servo.kv", "[0, inf)");
  refuses({{"velocity_from", std::string("guess")}}, "velocity_from", "difference, simulation");
  refuses({{"sample_period", 0.0}}, "sample_period", "(0, inf)");
  // Unstable servo gains, or a pose the torque limits cannot hold: the step response at
  // construction says so.
  CHECK_THROWS_WITH(make_plugin<Plant>("mujoco", {{"servo.kv", 2000.0}}), Catch::Contains("servo is unstable"));
  CHECK_THROWS_WITH(make_plugin<Plant>("mujoco", {{"hold", kHold}, {"servo.torque_limit", std::vector<double>{150, 20, 150, 28, 28, 28}}}),
                    Catch::Contains("servo.torque_limit") && Catch::Contains("hold"));
}

TEST_CASE("mujoco: wrongly sized buffers are refused, not written past", "[mujoco]") {
  auto plant = make_plugin<Plant>("mujoco");
  PlantMeasurement m = sized(*plant);
  m.q.resize(2);
  CHECK_THROWS_WITH(plant->measure(m), Catch::Contains("expected 3, got 2"));
  CHECK_THROWS_WITH(plant->apply(VectorXd::Zero(6)), Catch::Contains("expected 3, got 6"));
  VectorXd x(3);
  Eigen::MatrixXd jacobian(3, 6);
  CHECK_THROWS_WITH(plant->kinematics(VectorXd::Zero(3), x, jacobian), Catch::Contains("3 x 3, got 3 x 6"));
}
