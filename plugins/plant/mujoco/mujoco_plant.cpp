// The `mujoco` plant: an MJCF arm simulated by MuJoCo under an inner velocity servo like
// the UR's (speedj's acceleration ramp, velocity and torque limits, a PI velocity loop at
// 500 Hz under the 0.01 s control period), with gravity and the model's damping, armature
// and friction; plus what the kinematic plant offers: command latency in whole periods and
// seeded sensor noise. It declares the loop delay it identifies from its own step response
// (loop_delay.hpp) and reports per-period torques and velocities (colearn/plant_signals.hpp).
// Settings: README.md.
#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "arm_loop.hpp"
#include "colearn/checkpoint.hpp"
#include "colearn/error.hpp"
#include "colearn/plant.hpp"
#include "colearn/plant_signals.hpp"
#include "colearn/plugin.hpp"
#include "colearn/random.hpp"
#include "loop_delay.hpp"
#include "mujoco_arm.hpp"

#ifndef COLEARN_MODELS_FROM_PLUGINS
#define COLEARN_MODELS_FROM_PLUGINS "../../../share/colearn/models"
#endif

namespace colearn::mujoco_plant {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kShipped = "colearn:";

ParamSpecs mujoco_params() {
  return {
      ParamSpec::string("model", "colearn:ur5e.xml",
                        "MJCF file of the arm (relative: to the file that names it), or colearn:NAME for a model "
                        "installed with colearn (colearn:ur5e.xml: the UR5e, models/ur5e.xml)")
          .as_path(),
      ParamSpec::string("site", "flange", "site of the model whose position is x"),
      ParamSpec::int_list("active_joints", {0, 1, 2},
                          "model joints the host drives and sees (indices in the model's joint order, distinct)")
          .min(0)
          .required_non_empty(),
      ParamSpec::real_list("hold", {0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0},
                           "angles of all the model's joints; the servo holds the inactive ones here")
          .with_unit("rad"),
      ParamSpec::real("sample_period", 0.01, "control period (the real arm's RTDE period)").min(0.0, true).with_unit("s"),
      ParamSpec::integer("latency_steps", 0, "a command reaches the servo this many periods after apply()").min(0).max(1000),
      ParamSpec::real("noise_q", 0.0, "std of the Gaussian noise on measured q").min(0.0).with_unit("rad"),
      ParamSpec::real("noise_x_dot", 0.0, "std of the Gaussian noise on measured x_dot").min(0.0).with_unit("m/s"),
      ParamSpec::integer("noise_seed", 0, "added to the reset() seed to seed the noise stream").min(0),
      ParamSpec::string("velocity_from", "difference",
                        "measured q_dot and x_dot: difference = the mean over the period ((q_k - q_{k-1})/dt, "
                        "(x_k - x_{k-1})/dt), simulation = MuJoCo's joint velocity and J(q) q_dot at the period's end")
          .one_of({"difference", "simulation"}),
      ParamSpec::real("servo.rate", 500.0, "rate of the inner servo (URScript's 500 Hz); its period divides sample_period")
          .min(0.0, true)
          .with_unit("Hz"),
      ParamSpec::integer("servo.reaction_cycles", 1,
                         "servo periods from a command's arrival to the first one that acts on it (the e-series "
                         "reacts within one control cycle); less than a control period (longer: latency_steps)")
          .min(0),
      ParamSpec::real("servo.acceleration", 10.0,
                      "speedj's acceleration of the leading axis: the velocity reference ramps to the command at most "
                      "this fast; 0 = no ramp")
          .min(0.0)
          .with_unit("rad/s^2"),
      ParamSpec::real_list("servo.velocity_limit", {kPi},
                           "|command| limit: one value for all active joints or one per active joint; 0 = none (UR5e: "
                           "pi rad/s)")
          .min(0.0)
          .with_unit("rad/s")
          .required_non_empty(),
      ParamSpec::real_list("servo.torque_limit", {150.0, 150.0, 150.0, 28.0, 28.0, 28.0},
                           "|torque| limit: one value for all the model's joints or one per joint; 0 = none (UR5e: "
                           "150 N m joints 0-2, 28 N m joints 3-5)")
          .min(0.0)
          .with_unit("N m")
          .required_non_empty(),
      ParamSpec::real("servo.kv", 200.0, "velocity feedback gain of the PI velocity loop (per unit inertia)")
          .min(0.0)
          .with_unit("1/s"),
      ParamSpec::real("servo.ki", 10000.0, "position (integral) feedback gain of the PI velocity loop (per unit inertia)")
          .min(0.0)
          .with_unit("1/s^2"),
  };
}

/// The folder of this plugin library (build/lib/colearn/plugins or <prefix>/<libdir>/colearn/plugins).
fs::path plugin_folder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&plugin_folder), &info) != 0 && info.dli_fname)
    return fs::absolute(info.dli_fname).parent_path();
  return {};
}

/// The MJCF file the `model` parameter names (README.md, "The model").
std::string resolve_model(const std::string& given) {
  if (given.rfind(kShipped, 0) == 0) {
    const std::string name = given.substr(std::string(kShipped).size());
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
      throw ConfigError("model", fmt::format("colearn:NAME with NAME a file of colearn's model folder, got '{}'", given));
    const fs::path here = plugin_folder();
    std::vector<std::string> tried;
    // Installed (share/colearn/models beside lib/), then the build tree's copy.
    for (const char* relative : {COLEARN_MODELS_FROM_PLUGINS, "../../../share/colearn/models"}) {
      const fs::path candidate = (here / relative / name).lexically_normal();
      std::error_code ec;
      if (fs::is_regular_file(candidate, ec)) return candidate.string();
      tried.push_back(candidate.string());
    }
    throw ConfigError("model", fmt::format("a model installed with colearn; '{}' is in none of: {}", given, fmt::join(tried, ", ")));
  }
  return given;  // absolute: the host applied the path rule (ParamSpec::as_path)
}

/// One value for every entry or one per entry, as a vector of `n`.
Eigen::VectorXd one_or_each(const Params& params, const char* key, Eigen::Index n, const std::string& what) {
  const auto& values = params.get_real_list(key);
  if (values.size() != 1 && static_cast<Eigen::Index>(values.size()) != n)
    throw ConfigError(key, fmt::format("one value or one per {} ({}), got {} values", what, n, values.size()));
  Eigen::VectorXd out(n);
  for (Eigen::Index i = 0; i < n; ++i) out(i) = values.size() == 1 ? values[0] : values[static_cast<std::size_t>(i)];
  return out;
}

/// How many `part`s make `whole`, when that is a whole number (to 1e-6 of one part).
long whole_multiple(double whole, double part) {
  const double ratio = whole / part;
  const long n = std::lround(ratio);
  return n >= 1 && std::abs(ratio - static_cast<double>(n)) < 1e-6 ? n : 0;
}

/// `active_joints`: distinct indices of the model's joints.
std::vector<int> active_joints(const Params& params, const Arm& arm) {
  const auto& active = params.get_int_list("active_joints");
  for (std::size_t i = 0; i < active.size(); ++i) {
    if (active[i] >= arm.joints())
      throw ConfigError("active_joints", fmt::format("joint indices of the model (0..{}: {}), got {}", arm.joints() - 1,
                                                     fmt::join(arm.joint_names, ", "), active[i]));
    for (std::size_t k = 0; k < i; ++k)
      if (active[i] == active[k])
        throw ConfigError("active_joints", fmt::format("distinct joint indices (joint {} is listed twice)", active[i]));
  }
  return std::vector<int>(active.begin(), active.end());
}

/// `hold`: one angle per model joint, inside its range.
Eigen::VectorXd hold_pose(const Params& params, const Arm& arm) {
  const auto& hold = params.get_real_list("hold");
  if (static_cast<int>(hold.size()) != arm.joints())
    throw ConfigError("hold", fmt::format("{} joint angles (the joints of '{}': {}), got {}", arm.joints(), arm.file,
                                          fmt::join(arm.joint_names, ", "), hold.size()));
  Eigen::VectorXd q(arm.joints());
  for (int j = 0; j < arm.joints(); ++j) {
    q(j) = hold[static_cast<std::size_t>(j)];
    if (!(q(j) >= arm.lower(j) && q(j) <= arm.upper(j)))
      throw ConfigError("hold", fmt::format("angles inside the model's joint ranges (joint {} '{}': {} is outside [{}, {}])",
                                            j, arm.joint_names[static_cast<std::size_t>(j)], q(j), arm.lower(j),
                                            arm.upper(j)));
  }
  return q;
}

/// The control period, latency, measurement and servo settings, checked against the model.
LoopSetup loop_setup(const Params& params, const Arm& arm, std::vector<int> active) {
  LoopSetup setup;
  setup.active = std::move(active);
  setup.dt = params.get_real("sample_period");
  setup.latency = static_cast<int>(params.get_int("latency_steps"));
  setup.velocity_from_simulation = params.get_string("velocity_from") == "simulation";
  ServoSettings& servo = setup.servo;
  const double rate = params.get_real("servo.rate");
  servo.period = 1.0 / rate;
  setup.servo_steps = static_cast<int>(whole_multiple(setup.dt, servo.period));
  if (setup.servo_steps == 0)
    throw ConfigError("servo.rate", fmt::format("a rate whose period divides sample_period {} s (e.g. 500 Hz: 5 servo "
                                                "periods per control period), got {} Hz",
                                                setup.dt, rate));
  const double timestep = arm.model->opt.timestep;
  servo.physics_steps = static_cast<int>(whole_multiple(servo.period, timestep));
  if (servo.physics_steps == 0)
    throw ConfigError("servo.rate", fmt::format("a servo period 1/rate that is a whole number of the model's timestep "
                                                "{} s ('{}'), got 1/{} Hz = {} s",
                                                timestep, arm.file, rate, servo.period));
  servo.reaction_cycles = static_cast<int>(params.get_int("servo.reaction_cycles"));
  if (servo.reaction_cycles >= setup.servo_steps)
    throw ConfigError("servo.reaction_cycles",
                      fmt::format("fewer servo periods than one control period has ({}); a longer delay is latency_steps, "
                                  "got {}",
                                  setup.servo_steps, servo.reaction_cycles));
  servo.acceleration = params.get_real("servo.acceleration");
  servo.kv = params.get_real("servo.kv");
  servo.ki = params.get_real("servo.ki");
  const auto r = static_cast<Eigen::Index>(setup.active.size());
  const Eigen::VectorXd velocity_limit = one_or_each(params, "servo.velocity_limit", r, "active joint");
  servo.velocity_limit.setZero(arm.joints());
  for (Eigen::Index a = 0; a < r; ++a) servo.velocity_limit(setup.active[static_cast<std::size_t>(a)]) = velocity_limit(a);
  servo.torque_limit = one_or_each(params, "servo.torque_limit", arm.joints(), fmt::format("joint of the model '{}'", arm.file));
  return setup;
}

class MujocoPlant final : public Plant, public PlantSignals {
 public:
  MujocoPlant(const Params& params, const HostContext& context)
      : arm_(load_arm(resolve_model(params.get_string("model")), params.get_string("site"))) {
    // The plant's servo drives the joints with torques; the model's own actuators (if any)
    // would add their forces: they are switched off.
    arm_.model->opt.disableflags |= mjDSBL_ACTUATION;
    setup_ = loop_setup(params, arm_, active_joints(params, arm_));
    hold_ = hold_pose(params, arm_);
    noise_q_ = params.get_real("noise_q");
    noise_x_dot_ = params.get_real("noise_x_dot");
    noise_seed_ = static_cast<std::uint64_t>(params.get_int("noise_seed"));

    // The delay this loop declares: identified from its own step response (loop_delay.hpp).
    response_ = identify_loop_response(arm_, setup_, hold_);

    loop_ = std::make_unique<ArmLoop>(arm_, setup_);
    kinematics_data_ = make_data(arm_);
    q_noise_.setZero(joints());
    x_dot_noise_.setZero();
    jacp_.setZero(3, arm_.model->nv);
    for (Eigen::Index a = 0; a < joints(); ++a) {
      signal_names_.push_back(fmt::format("q_dot{}", a));
      signal_names_.push_back(fmt::format("tau{}", a));
    }
    signal_names_.push_back("ramp_limited");
    signal_names_.push_back("torque_limited");
    reset_to(hold_, 0);
  }

  // The loop holds a reference to arm_: the plant stays where it was built.
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  PlantInfo info() const override {
    PlantInfo info;
    info.joints = joints();
    info.task_dim = 3;
    info.sample_period = setup_.dt;
    info.command_latency_steps = setup_.latency;
    info.equivalent_delay_steps = response_.equivalent_delay;
    for (int j : setup_.active) info.joint_names.push_back(arm_.joint_names[static_cast<std::size_t>(j)]);
    return info;
  }

  void reset(const Eigen::Ref<const Eigen::VectorXd>& q0, std::uint64_t seed) override {
    check_size("reset: q0", q0.size(), joints());
    Eigen::VectorXd q = hold_;
    for (Eigen::Index a = 0; a < joints(); ++a) {
      const int j = setup_.active[static_cast<std::size_t>(a)];
      if (!(q0(a) >= arm_.lower(j) && q0(a) <= arm_.upper(j)))
        throw Error(fmt::format("mujoco reset: joint {} ({}) start angle {} is outside its range [{}, {}] in '{}'", j,
                                arm_.joint_names[static_cast<std::size_t>(j)], q0(a), arm_.lower(j), arm_.upper(j),
                                arm_.file));
      q(j) = q0(a);
    }
    reset_to(q, seed);
  }

  void apply(const Eigen::Ref<const Eigen::VectorXd>& q_dot_cmd) override {
    check_size("apply: q_dot_cmd", q_dot_cmd.size(), joints());
    loop_->period(q_dot_cmd);
    draw_noise();
  }

  void measure(PlantMeasurement& m) const override {
    check_size("measure: q", m.q.size(), joints());
    check_size("measure: q_dot", m.q_dot.size(), joints());
    check_size("measure: x", m.x.size(), 3);
    check_size("measure: x_dot", m.x_dot.size(), 3);
    const PeriodOutput& out = loop_->output();
    for (Eigen::Index a = 0; a < joints(); ++a) m.q(a) = loop_->q(setup_.active[static_cast<std::size_t>(a)]) + q_noise_(a);
    m.q_dot = out.q_dot;
    m.x = out.x;
    m.x_dot = out.x_dot + x_dot_noise_;
  }

  void kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> x,
                  Eigen::Ref<Eigen::MatrixXd> jacobian) const override {
    check_size("kinematics: q", q.size(), joints());
    check_size("kinematics: x", x.size(), 3);
    if (jacobian.rows() != 3 || jacobian.cols() != joints())
      throw Error(fmt::format("mujoco kinematics: wrong jacobian size: expected 3 x {}, got {} x {}", joints(),
                              jacobian.rows(), jacobian.cols()));
    const mjModel* m = arm_.model.get();
    mjData* d = kinematics_data_.get();
    for (int j = 0; j < arm_.joints(); ++j) d->qpos[arm_.qpos_address[static_cast<std::size_t>(j)]] = hold_(j);
    for (Eigen::Index a = 0; a < joints(); ++a)
      d->qpos[arm_.qpos_address[static_cast<std::size_t>(setup_.active[static_cast<std::size_t>(a)])]] = q(a);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_jacSite(m, d, jacp_.data(), nullptr, arm_.site);
    for (int i = 0; i < 3; ++i) x(i) = d->site_xpos[3 * arm_.site + i];
    for (Eigen::Index a = 0; a < joints(); ++a)
      jacobian.col(a) = jacp_.col(arm_.dof_address[static_cast<std::size_t>(setup_.active[static_cast<std::size_t>(a)])]);
  }

  std::vector<std::string> signal_names() const override { return signal_names_; }

  void signals(Eigen::Ref<Eigen::VectorXd> values) const override {
    check_size("signals: values", values.size(), static_cast<Eigen::Index>(signal_names_.size()));
    const PeriodOutput& out = loop_->output();
    for (Eigen::Index a = 0; a < joints(); ++a) {
      values(2 * a) = out.q_dot(a);
      values(2 * a + 1) = out.torque(a);
    }
    values(2 * joints()) = out.ramp_limited;
    values(2 * joints() + 1) = out.torque_limited;
  }

  bool has_state() const override { return true; }

  void save_state(CheckpointWriter& out) const override {
    out.put_string("plant", "mujoco");
    loop_->save(out);
    out.put_matrix("q_noise", q_noise_);
    out.put_matrix("x_dot_noise", x_dot_noise_);
    out.put_random_engine("noise_engine", noise_.engine());
    out.put_int("noise_has_spare", noise_.has_spare() ? 1 : 0);
    out.put_real("noise_spare", noise_.spare());
  }

  void load_state(const CheckpointReader& in) override {
    if (!in.has("plant") || in.get_string("plant") != "mujoco") in.fail("not the state of a mujoco plant");
    loop_->load(in);
    in.get_matrix("q_noise", q_noise_);
    in.get_matrix("x_dot_noise", x_dot_noise_);
    std::mt19937_64 engine;
    in.get_random_engine("noise_engine", engine);
    noise_.restore(engine, in.get_int("noise_has_spare") != 0, in.get_real("noise_spare"));
  }

 private:
  Eigen::Index joints() const { return static_cast<Eigen::Index>(setup_.active.size()); }

  static void check_size(const char* what, Eigen::Index got, Eigen::Index expected) {
    if (got != expected)
      throw Error(fmt::format("mujoco {}: wrong argument size: expected {}, got {} (size buffers from info())", what,
                              expected, got));
  }

  void reset_to(const Eigen::VectorXd& q, std::uint64_t seed) {
    loop_->reset(q);
    noise_.seed(seed + noise_seed_);
    draw_noise();
  }

  void draw_noise() {
    if (noise_q_ > 0.0)
      for (Eigen::Index a = 0; a < joints(); ++a) q_noise_(a) = noise_q_ * noise_();
    if (noise_x_dot_ > 0.0)
      for (int i = 0; i < 3; ++i) x_dot_noise_(i) = noise_x_dot_ * noise_();
  }

  // Constant model and settings.
  Arm arm_;
  LoopSetup setup_;
  Eigen::VectorXd hold_;  // all model joints
  double noise_q_ = 0.0, noise_x_dot_ = 0.0;
  std::uint64_t noise_seed_ = 0;
  LoopResponse response_;
  std::vector<std::string> signal_names_;

  // State.
  std::unique_ptr<ArmLoop> loop_;
  Eigen::VectorXd q_noise_;  // r: noise of the current measurement
  Eigen::Vector3d x_dot_noise_;
  NormalDraw noise_;  // colearn/random.hpp: portable Box-Muller

  // Scratch of kinematics() (const: the ground truth at any q, apart from the run's data).
  DataPtr kinematics_data_;
  mutable Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp_;
};

}  // namespace
}  // namespace colearn::mujoco_plant

COLEARN_PLUGIN(colearn::Plant, colearn::mujoco_plant::MujocoPlant, "mujoco", "1.0.0",
               "an MJCF arm in MuJoCo (default: the UR5e) under a UR-like velocity servo, with latency and seeded noise",
               colearn::mujoco_plant::mujoco_params)
