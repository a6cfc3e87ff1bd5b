// An out-of-tree controller: resolved-rate control (eq. 44) with an integral term,
//     v = x_dot_d - a e - k_i * integral of e dt,   e = x - x_d,
//     q_dot_cmd = pinv_lambda(J) v,
// built on the SDK's damped inverse. It has state (the integral), so it implements
// reset(), and save_state()/load_state() for a resumed run; it reads the sample period
// from setup().
#include <string>

#include "colearn/checkpoint.hpp"
#include "colearn/plugin.hpp"
#include "colearn/resolved_rate.hpp"

namespace {

colearn::ParamSpecs pi_params() {
  using colearn::ParamSpec;
  return {
      ParamSpec::real("feedback_gain", 2.0, "a: proportional gain on the position error").min(0.0, true).with_unit("1/s"),
      ParamSpec::real("integral_gain", 0.5, "k_i: gain on the integrated position error").min(0.0).with_unit("1/s^2"),
      ParamSpec::real("damping", 0.01, "lambda of the damped pseudo-inverse").min(0.0).with_unit("m"),
  };
}

class PiResolvedRate final : public colearn::Controller {
 public:
  PiResolvedRate(const colearn::Params& params, const colearn::HostContext&)
      : gain_(params.get_real("feedback_gain")),
        integral_gain_(params.get_real("integral_gain")),
        damping_(params.get_real("damping")),
        inverse_(damping_) {}

  void setup(const colearn::ControlShape& shape) override {
    if (shape.task_dim != 3) throw colearn::Error("pi_resolved_rate: needs a 3-d task position");
    dt_ = shape.sample_period;
  }

  void reset() override { integral_.setZero(); }
  // What carries from one period to the next: the integral (asked_ is set by command()).
  void save_state(colearn::CheckpointWriter& out) const override { out.put_matrix("integral", integral_); }
  void load_state(const colearn::CheckpointReader& in) override { in.get_matrix("integral", integral_); }

  void command(const colearn::ControlInput& in, Eigen::Ref<Eigen::VectorXd> q_dot_cmd) override {
    const Eigen::Vector3d error = Eigen::Vector3d(in.x) - Eigen::Vector3d(in.x_d);
    integral_ += dt_ * error;
    asked_ = Eigen::Vector3d(in.x_dot_d) - gain_ * error - integral_gain_ * integral_;
    inverse_.solve(in.jacobian, asked_, q_dot_cmd);
  }

  // The velocity this period's command asked for is asked_ (set by command()).
  void feedback_error(const colearn::ControlInput&, const Eigen::Ref<const Eigen::VectorXd>& x_dot,
                      Eigen::Ref<Eigen::VectorXd> eps) const override {
    eps.head<3>() = Eigen::Vector3d(x_dot) - asked_;
  }

  std::string describe() const override {
    return "pi_resolved_rate: a " + std::to_string(gain_) + " 1/s, k_i " + std::to_string(integral_gain_) +
           " 1/s^2, damping " + std::to_string(damping_) + " m";
  }

 private:
  double gain_, integral_gain_, damping_, dt_ = 0.0;
  colearn::DampedPseudoInverse inverse_;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero(), asked_ = Eigen::Vector3d::Zero();
};

}  // namespace

COLEARN_PLUGIN(colearn::Controller, PiResolvedRate, "pi_resolved_rate", "1.0.0",
               "resolved-rate control with an integral term on the position error", pi_params)
