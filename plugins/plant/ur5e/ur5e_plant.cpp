// The `ur5e` plant: UR5e kinematics driven by joint-velocity commands, with what a real
// arm adds: command latency, velocity and joint limits, seeded measurement noise.
// See README.md for the settings.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "colearn/checkpoint.hpp"
#include "colearn/error.hpp"
#include "colearn/plant.hpp"
#include "colearn/plugin.hpp"
#include "colearn/random.hpp"
#include "ur5e_kinematics.hpp"

namespace colearn::ur5e {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
const char* const kJointNames[6] = {"shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"};

ParamSpecs ur5e_params() {
  return {
      ParamSpec::int_list("active_joints", {0, 1, 2}, "joints the host drives and sees (indices 0..5, distinct)")
          .min(0)
          .max(5)
          .required_non_empty(),
      ParamSpec::real_list("hold", {0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0},
                           "angles of all 6 joints; the inactive ones stay here")
          .with_unit("rad"),
      ParamSpec::real("sample_period", 0.01, "control period (the real arm's RTDE period)")
          .min(0.0, true)
          .with_unit("s"),
      ParamSpec::integer("latency_steps", 0, "a command takes effect this many periods after apply()").min(0).max(1000),
      ParamSpec::real("noise_q", 0.0, "std of the Gaussian noise on measured q").min(0.0).with_unit("rad"),
      ParamSpec::real("noise_x_dot", 0.0, "std of the Gaussian noise on measured x_dot").min(0.0).with_unit("m/s"),
      ParamSpec::integer("noise_seed", 0, "added to the reset() seed to seed the noise stream").min(0),
      ParamSpec::real_list("velocity_limit", {0.0},
                           "|q_dot| limit: one value for all active joints or one per active joint; 0 = none")
          .min(0.0)
          .with_unit("rad/s")
          .required_non_empty(),
      ParamSpec::real_list("joint_limits.lower", {-kTwoPi, -kTwoPi, -kTwoPi, -kTwoPi, -kTwoPi, -kTwoPi},
                           "lower joint limits of all 6 joints; motion stops there")
          .with_unit("rad"),
      ParamSpec::real_list("joint_limits.upper", {kTwoPi, kTwoPi, kTwoPi, kTwoPi, kTwoPi, kTwoPi},
                           "upper joint limits of all 6 joints; motion stops there")
          .with_unit("rad"),
      ParamSpec::string("x_dot_from", "difference",
                        "measured x_dot: difference = (x_k - x_{k-1})/dt, jacobian = J(q_{k-1}) q_dot")
          .one_of({"difference", "jacobian"}),
  };
}

class Ur5ePlant final : public Plant {
 public:
  Ur5ePlant(const Params& params, const HostContext& /*context*/) : dh_(ur5e_dh()) {
    const auto& active = params.get_int_list("active_joints");
    for (std::size_t i = 0; i < active.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (active[i] == active[j])
          throw ConfigError("active_joints", fmt::format("distinct joint indices (joint {} is listed twice)", active[i]));
    active_.assign(active.begin(), active.end());
    const Eigen::Index r = joints();

    const auto& hold = params.get_real_list("hold");
    if (hold.size() != 6) throw ConfigError("hold", fmt::format("6 joint angles, got {}", hold.size()));
    const auto& lower = params.get_real_list("joint_limits.lower");
    const auto& upper = params.get_real_list("joint_limits.upper");
    if (lower.size() != 6) throw ConfigError("joint_limits.lower", fmt::format("6 values, got {}", lower.size()));
    if (upper.size() != 6) throw ConfigError("joint_limits.upper", fmt::format("6 values, got {}", upper.size()));
    for (int i = 0; i < 6; ++i) {
      hold_(i) = hold[i];
      lower_(i) = lower[i];
      upper_(i) = upper[i];
      if (!(lower[i] < upper[i]))
        throw ConfigError("joint_limits.upper",
                          fmt::format("upper > lower for every joint (joint {}: lower {}, upper {})", i, lower[i], upper[i]));
      if (hold[i] < lower[i] || hold[i] > upper[i])
        throw ConfigError("hold", fmt::format("angles inside the joint limits (joint {}: {} is outside [{}, {}])", i,
                                              hold[i], lower[i], upper[i]));
    }

    dt_ = params.get_real("sample_period");
    latency_ = static_cast<int>(params.get_int("latency_steps"));
    noise_q_ = params.get_real("noise_q");
    noise_x_dot_ = params.get_real("noise_x_dot");
    noise_seed_ = static_cast<std::uint64_t>(params.get_int("noise_seed"));
    x_dot_from_jacobian_ = params.get_string("x_dot_from") == "jacobian";

    const auto& limit = params.get_real_list("velocity_limit");
    if (limit.size() != 1 && static_cast<Eigen::Index>(limit.size()) != r)
      throw ConfigError("velocity_limit", fmt::format("one value or one per active joint ({}), got {} values", r, limit.size()));
    velocity_limit_.resize(r);
    for (Eigen::Index j = 0; j < r; ++j) velocity_limit_(j) = limit.size() == 1 ? limit[0] : limit[j];

    // Every buffer the control loop touches is sized here, once.
    pending_.setZero(r, latency_);
    applied_.setZero(r);
    q_noise_.setZero(r);
    x_dot_noise_.setZero();
    reset_to(hold_, 0);
  }

  PlantInfo info() const override {
    PlantInfo info;
    info.joints = joints();
    info.task_dim = 3;
    info.sample_period = dt_;
    info.command_latency_steps = latency_;
    for (int j : active_) info.joint_names.emplace_back(kJointNames[j]);
    return info;
  }

  void reset(const Eigen::Ref<const Eigen::VectorXd>& q0, std::uint64_t seed) override {
    check_size("reset: q0", q0.size(), joints());
    JointVector q = hold_;
    for (Eigen::Index j = 0; j < joints(); ++j) {
      const int joint = active_[j];
      if (!std::isfinite(q0(j)) || q0(j) < lower_(joint) || q0(j) > upper_(joint))
        throw Error(fmt::format("ur5e reset: joint {} ({}) start angle {} is outside its limits [{}, {}] rad", joint,
                                kJointNames[joint], q0(j), lower_(joint), upper_(joint)));
      q(joint) = q0(j);
    }
    reset_to(q, seed);
  }

  void apply(const Eigen::Ref<const Eigen::VectorXd>& q_dot_cmd) override {
    check_size("apply: q_dot_cmd", q_dot_cmd.size(), joints());
    // Latency: the command leaves the queue latency_ periods after it entered it.
    if (latency_ == 0) {
      applied_ = q_dot_cmd;
    } else {
      applied_ = pending_.col(head_);
      pending_.col(head_) = q_dot_cmd;
      head_ = (head_ + 1) % latency_;
    }
    const JointVector q_before = q_;
    for (Eigen::Index j = 0; j < joints(); ++j) {
      const int joint = active_[j];
      double v = std::isfinite(applied_(j)) ? applied_(j) : 0.0;  // a real arm refuses NaN: stand still
      if (velocity_limit_(j) > 0.0) v = std::clamp(v, -velocity_limit_(j), velocity_limit_(j));
      const double target = q_(joint) + v * dt_;
      const double reached = std::clamp(target, lower_(joint), upper_(joint));
      // What the joint actually did over the period (0 once it sits on a limit).
      applied_(j) = reached == target ? v : (reached - q_(joint)) / dt_;
      q_(joint) = reached;
    }
    if (x_dot_from_jacobian_) {
      // Eq. 41 at the start of the period: x_dot = J(q_{k-1}) q_dot.
      flange_position_jacobian(dh_, q_before, x_, full_jacobian_);
      x_dot_.setZero();
      for (Eigen::Index j = 0; j < joints(); ++j) x_dot_ += full_jacobian_.col(active_[j]) * applied_(j);
      flange_position(dh_, q_, x_);
    } else {
      x_prev_ = x_;
      flange_position(dh_, q_, x_);
      x_dot_ = (x_ - x_prev_) / dt_;
    }
    draw_noise();
  }

  void measure(PlantMeasurement& m) const override {
    check_size("measure: q", m.q.size(), joints());
    check_size("measure: q_dot", m.q_dot.size(), joints());
    check_size("measure: x", m.x.size(), 3);
    check_size("measure: x_dot", m.x_dot.size(), 3);
    for (Eigen::Index j = 0; j < joints(); ++j) m.q(j) = q_(active_[j]) + q_noise_(j);
    m.q_dot = applied_;
    m.x = x_;
    m.x_dot = x_dot_ + x_dot_noise_;
  }

  void kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> x,
                  Eigen::Ref<Eigen::MatrixXd> jacobian) const override {
    check_size("kinematics: q", q.size(), joints());
    check_size("kinematics: x", x.size(), 3);
    if (jacobian.rows() != 3 || jacobian.cols() != joints())
      throw Error(fmt::format("ur5e kinematics: wrong jacobian size: expected 3 x {}, got {} x {}", joints(),
                              jacobian.rows(), jacobian.cols()));
    JointVector full = hold_;
    for (Eigen::Index j = 0; j < joints(); ++j) full(active_[j]) = q(j);
    Eigen::Vector3d position;
    PositionJacobian full_jacobian;
    flange_position_jacobian(dh_, full, position, full_jacobian);
    for (int i = 0; i < 3; ++i) x(i) = position(i);
    for (Eigen::Index j = 0; j < joints(); ++j) jacobian.col(j) = full_jacobian.col(active_[j]);
  }

  bool has_state() const override { return true; }

  void save_state(CheckpointWriter& out) const override {
    out.put_string("plant", "ur5e");
    out.put_ints("active_joints", std::vector<std::int64_t>(active_.begin(), active_.end()));
    out.put_int("latency_steps", latency_);
    out.put_matrix("q", q_);
    out.put_matrix("pending", pending_);
    out.put_int("head", head_);
    out.put_matrix("applied", applied_);
    out.put_matrix("x", x_);
    out.put_matrix("x_prev", x_prev_);
    out.put_matrix("x_dot", x_dot_);
    out.put_matrix("q_noise", q_noise_);
    out.put_matrix("x_dot_noise", x_dot_noise_);
    out.put_random_engine("noise_engine", noise_.engine());
    out.put_int("noise_has_spare", noise_.has_spare() ? 1 : 0);
    out.put_real("noise_spare", noise_.spare());
  }

  void load_state(const CheckpointReader& in) override {
    if (!in.has("plant") || in.get_string("plant") != "ur5e") in.fail("not the state of a ur5e plant");
    const std::vector<std::int64_t> active = in.get_ints("active_joints");
    if (active != std::vector<std::int64_t>(active_.begin(), active_.end()))
      in.fail("written for other active_joints than this plant's");
    if (in.get_int("latency_steps") != latency_)
      in.fail(fmt::format("written for latency_steps {}; this plant has {}", in.get_int("latency_steps"), latency_));
    in.get_matrix("q", q_);
    in.get_matrix("pending", pending_);
    const std::int64_t head = in.get_int("head");
    if (head < 0 || (latency_ > 0 && head >= latency_) || (latency_ == 0 && head != 0)) in.fail("damaged latency queue");
    head_ = static_cast<int>(head);
    in.get_matrix("applied", applied_);
    in.get_matrix("x", x_);
    in.get_matrix("x_prev", x_prev_);
    in.get_matrix("x_dot", x_dot_);
    in.get_matrix("q_noise", q_noise_);
    in.get_matrix("x_dot_noise", x_dot_noise_);
    std::mt19937_64 engine;
    in.get_random_engine("noise_engine", engine);
    noise_.restore(engine, in.get_int("noise_has_spare") != 0, in.get_real("noise_spare"));
  }

 private:
  Eigen::Index joints() const { return static_cast<Eigen::Index>(active_.size()); }

  static void check_size(const char* what, Eigen::Index got, Eigen::Index expected) {
    if (got != expected)
      throw Error(fmt::format("ur5e {}: wrong argument size: expected {}, got {} (size buffers from info())", what,
                              expected, got));
  }

  void reset_to(const JointVector& q, std::uint64_t seed) {
    q_ = q;
    pending_.setZero();
    head_ = 0;
    applied_.setZero();
    flange_position(dh_, q_, x_);
    x_prev_ = x_;
    x_dot_.setZero();
    noise_.seed(seed + noise_seed_);
    draw_noise();
  }

  void draw_noise() {
    if (noise_q_ > 0.0)
      for (Eigen::Index j = 0; j < joints(); ++j) q_noise_(j) = noise_q_ * noise_();
    if (noise_x_dot_ > 0.0)
      for (int i = 0; i < 3; ++i) x_dot_noise_(i) = noise_x_dot_ * noise_();
  }

  // Constant model.
  DhParameters dh_;
  std::vector<int> active_;
  JointVector hold_, lower_, upper_;
  Eigen::VectorXd velocity_limit_;
  double dt_ = 0.01;
  int latency_ = 0;
  double noise_q_ = 0.0, noise_x_dot_ = 0.0;
  std::uint64_t noise_seed_ = 0;
  bool x_dot_from_jacobian_ = false;

  // State.
  JointVector q_;                 // true angles of all 6 joints
  Eigen::MatrixXd pending_;       // r x latency: commands not yet applied, a ring from head_
  int head_ = 0;
  Eigen::VectorXd applied_;       // r: velocity actually applied over the last period
  Eigen::Vector3d x_, x_prev_, x_dot_;
  PositionJacobian full_jacobian_;
  Eigen::VectorXd q_noise_;       // r: noise of the current measurement
  Eigen::Vector3d x_dot_noise_;
  NormalDraw noise_;  // colearn/random.hpp: portable Box-Muller
};

}  // namespace
}  // namespace colearn::ur5e

COLEARN_PLUGIN(colearn::Plant, colearn::ur5e::Ur5ePlant, "ur5e", "1.0.0",
               "UR5e arm kinematics (DH), velocity commands with latency, limits and seeded noise",
               colearn::ur5e::ur5e_params)
