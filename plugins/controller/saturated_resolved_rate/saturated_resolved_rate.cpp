// The `saturated_resolved_rate` controller: eq. 44 as resolved_rate computes it, then
// scaled down as a whole when a joint would exceed its speed limit, so the command keeps
// its direction in joint space (and, up to the scale, in task space). See README.md.
#include <algorithm>
#include <string>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "colearn/plugin.hpp"
#include "colearn/resolved_rate.hpp"

namespace colearn::saturated_resolved_rate {
namespace {

ParamSpecs saturated_params() {
  return {
      ParamSpec::real("feedback_gain", 2.0, "a of eq. 44: how fast a position error is corrected").min(0.0, true).with_unit("1/s"),
      ParamSpec::real("damping", 0.01, "lambda of the damped pseudo-inverse (0: the exact pseudo-inverse)").min(0.0).with_unit("m"),
      ParamSpec::real("max_joint_speed", 0.5, "largest |q_dot_cmd_j| sent to any joint").min(0.0, true).with_unit("rad/s"),
  };
}

class SaturatedResolvedRate final : public Controller {
 public:
  SaturatedResolvedRate(const Params& params, const HostContext&)
      : gain_(params.get_real("feedback_gain")),
        damping_(params.get_real("damping")),
        limit_(params.get_real("max_joint_speed")),
        inverse_(damping_) {}

  void setup(const ControlShape& shape) override {
    if (shape.task_dim != 3)
      throw Error(fmt::format("controller saturated_resolved_rate: the damped inverse is written for a 3-d task "
                              "position; the plant has task_dim {}",
                              shape.task_dim));
  }

  void reset() override { scale_ = 1.0; }

  void command(const ControlInput& in, Eigen::Ref<Eigen::VectorXd> q_dot_cmd) override {
    x_ = in.x;
    x_d_ = in.x_d;
    x_dot_d_ = in.x_dot_d;
    inverse_.solve(in.jacobian, reference_velocity(x_, x_d_, x_dot_d_, gain_), q_dot_cmd);
    const double largest = q_dot_cmd.cwiseAbs().maxCoeff();
    scale_ = largest > limit_ ? limit_ / largest : 1.0;
    if (scale_ < 1.0) q_dot_cmd *= scale_;
  }

  /// Eq. 47 for the velocity actually asked for: eps = x_dot - s v, s the scale of this
  /// period's command (1 when no joint was at its limit: then resolved_rate's eps).
  void feedback_error(const ControlInput& in, const Eigen::Ref<const Eigen::VectorXd>& x_dot,
                      Eigen::Ref<Eigen::VectorXd> eps) const override {
    const Eigen::Vector3d x = in.x, x_d = in.x_d, x_dot_d = in.x_dot_d, measured = x_dot;
    const Eigen::Vector3d error = x - x_d;
    if (scale_ == 1.0) eps.head<3>() = (measured - x_dot_d) + gain_ * error;
    else eps.head<3>() = measured - scale_ * reference_velocity(x, x_d, x_dot_d, gain_);
  }

  std::string describe() const override {
    return fmt::format("saturated_resolved_rate: feedback gain {} 1/s, damping {} m, max joint speed {} rad/s", gain_,
                       damping_, limit_);
  }

 private:
  double gain_, damping_, limit_;
  DampedPseudoInverse inverse_;
  Eigen::Vector3d x_, x_d_, x_dot_d_;
  double scale_ = 1.0;  // of the last command(); feedback_error() follows the command of its period
};

}  // namespace
}  // namespace colearn::saturated_resolved_rate

COLEARN_PLUGIN(colearn::Controller, colearn::saturated_resolved_rate::SaturatedResolvedRate, "saturated_resolved_rate",
               "1.0.0", "eq. 44 scaled down as a whole so that no joint exceeds max_joint_speed",
               colearn::saturated_resolved_rate::saturated_params)
