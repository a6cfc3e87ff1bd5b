// The `resolved_rate` controller: the paper's eq. 44, q_dot = pinv_lambda(J_hat) (x_dot_d -
// a (x - x_d)), with the damped least-squares inverse. See README.md.
#include <string>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "colearn/plugin.hpp"
#include "colearn/resolved_rate.hpp"

namespace colearn::resolved_rate {
namespace {

ParamSpecs resolved_rate_params() {
  return {
      ParamSpec::real("feedback_gain", 2.0, "a of eq. 44: how fast a position error is corrected").min(0.0, true).with_unit("1/s"),
      ParamSpec::real("damping", 0.01, "lambda of the damped pseudo-inverse (0: the exact pseudo-inverse)").min(0.0).with_unit("m"),
  };
}

class ResolvedRate final : public Controller {
 public:
  ResolvedRate(const Params& params, const HostContext&)
      : gain_(params.get_real("feedback_gain")), damping_(params.get_real("damping")), inverse_(damping_) {}

  void setup(const ControlShape& shape) override {
    if (shape.task_dim != 3)
      throw Error(fmt::format("controller resolved_rate: the damped inverse is written for a 3-d task position; the "
                              "plant has task_dim {}",
                              shape.task_dim));
  }

  void command(const ControlInput& in, Eigen::Ref<Eigen::VectorXd> q_dot_cmd) override {
    x_ = in.x;
    x_d_ = in.x_d;
    x_dot_d_ = in.x_dot_d;
    inverse_.solve(in.jacobian, reference_velocity(x_, x_d_, x_dot_d_, gain_), q_dot_cmd);
  }

  /// Eq. 47: eps = (x_dot - x_dot_d) + a (x - x_d) = x_dot - v.
  void feedback_error(const ControlInput& in, const Eigen::Ref<const Eigen::VectorXd>& x_dot,
                      Eigen::Ref<Eigen::VectorXd> eps) const override {
    // Fixed-size 3 throughout: no packet wider than the vector.
    const Eigen::Vector3d x = in.x, x_d = in.x_d, x_dot_d = in.x_dot_d, measured = x_dot;
    const Eigen::Vector3d error = x - x_d;
    eps.head<3>() = (measured - x_dot_d) + gain_ * error;
  }

  std::string describe() const override {
    return fmt::format("resolved_rate: feedback gain {} 1/s, damping {} m", gain_, damping_);
  }

 private:
  double gain_, damping_;
  DampedPseudoInverse inverse_;
  Eigen::Vector3d x_, x_d_, x_dot_d_;
};

}  // namespace
}  // namespace colearn::resolved_rate

COLEARN_PLUGIN(colearn::Controller, colearn::resolved_rate::ResolvedRate, "resolved_rate", "1.0.0",
               "eq. 44: q_dot = pinv_lambda(J_hat) (x_dot_d - a (x - x_d)), damped least squares",
               colearn::resolved_rate::resolved_rate_params)
