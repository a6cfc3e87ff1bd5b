// An out-of-tree trajectory: an ellipse with semi-axes a (along u) and b (along v) in a
// base plane, placed with the SDK's centre parameters (centre or centre_from_q,
// ik_guess_q, plane).
#include <cmath>
#include <string>

#include "colearn/plugin.hpp"
#include "colearn/trajectory_centre.hpp"

namespace {

colearn::ParamSpecs ellipse_params() {
  using colearn::ParamSpec;
  colearn::ParamSpecs specs = colearn::centred_trajectory_params();
  specs.push_back(ParamSpec::real("semi_axis_u", 0.1, "semi-axis a along the plane's first axis").min(0.0, true).with_unit("m"));
  specs.push_back(ParamSpec::real("semi_axis_v", 0.05, "semi-axis b along the plane's second axis").min(0.0, true).with_unit("m"));
  specs.push_back(ParamSpec::real("period", 10.0, "time of one turn").min(0.0, true).with_unit("s"));
  return specs;
}

class Ellipse final : public colearn::Trajectory {
 public:
  Ellipse(const colearn::Params& params, const colearn::HostContext&)
      : placement_(params),
        a_(params.get_real("semi_axis_u")),
        b_(params.get_real("semi_axis_v")),
        w_(6.28318530717958647692 / params.get_real("period")) {}

  void setup(const colearn::Plant& plant) override { placement_.setup(plant); }

  void at(double t, Eigen::Ref<Eigen::VectorXd> x_d, Eigen::Ref<Eigen::VectorXd> x_dot_d) const override {
    const int u = placement_.u(), v = placement_.v();
    x_d = placement_.centre();
    x_d(u) += a_ * std::cos(w_ * t);
    x_d(v) += b_ * std::sin(w_ * t);
    x_dot_d.setZero();
    x_dot_d(u) = -a_ * w_ * std::sin(w_ * t);
    x_dot_d(v) = b_ * w_ * std::cos(w_ * t);
  }

  void start_guess(Eigen::Ref<Eigen::VectorXd> q) const override { q = placement_.start_guess(); }

  std::string describe() const override {
    return "ellipse: semi-axes " + std::to_string(a_) + " m and " + std::to_string(b_) + " m in plane " +
           placement_.plane();
  }

 private:
  colearn::CentredPlacement placement_;
  double a_, b_, w_;
};

}  // namespace

COLEARN_PLUGIN(colearn::Trajectory, Ellipse, "ellipse", "1.0.0", "an ellipse c + a cos(wt) u + b sin(wt) v",
               ellipse_params)
