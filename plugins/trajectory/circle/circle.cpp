// The `circle` trajectory: the circle C1 of the paper's UR5e tracking study. See README.md.
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "colearn/plugin.hpp"
#include "colearn/trajectory_centre.hpp"

namespace colearn::circle {
namespace {

ParamSpecs circle_params() {
  ParamSpecs specs = centred_trajectory_params();
  specs.push_back(ParamSpec::real("radius", 0.1, "radius R").min(0.0, true).with_unit("m"));
  specs.push_back(ParamSpec::real("period", 10.0, "time of one turn").min(0.0, true).with_unit("s"));
  return specs;
}

/// x_d(t) = centre + R (cos(w t) u + sin(w t) v), w = 2 pi / period, (u, v) the plane's
/// axes in order. Starts at centre + R u.
class Circle final : public Trajectory {
 public:
  Circle(const Params& params, const HostContext&)
      : placement_(params), radius_(params.get_real("radius")), period_(params.get_real("period")) {}

  void setup(const Plant& plant) override {
    placement_.setup(plant);
    centre_ = placement_.centre();
    u_ = placement_.u();
    v_ = placement_.v();
  }

  void at(double t, Eigen::Ref<Eigen::VectorXd> position, Eigen::Ref<Eigen::VectorXd> velocity) const override {
    constexpr double two_pi = 6.28318530717958647692;
    const double w = two_pi / period_;
    const double c = std::cos(w * t), s = std::sin(w * t);
    position = centre_;
    position(u_) += radius_ * c;
    position(v_) += radius_ * s;
    velocity.setZero();
    velocity(u_) = -radius_ * w * s;
    velocity(v_) = radius_ * w * c;
  }

  void start_guess(Eigen::Ref<Eigen::VectorXd> q) const override { q = placement_.start_guess(); }

  std::string describe() const override {
    return fmt::format("circle: centre ({:.4f}, {:.4f}, {:.4f}) m, radius {} m, period {} s, plane {}", centre_(0),
                       centre_(1), centre_(2), radius_, period_, placement_.plane());
  }

 private:
  CentredPlacement placement_;
  double radius_, period_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  int u_ = 0, v_ = 2;
};

}  // namespace
}  // namespace colearn::circle

COLEARN_PLUGIN(colearn::Trajectory, colearn::circle::Circle, "circle", "1.0.0",
               "the circle C1: x_d(t) = c + R (cos(wt) u + sin(wt) v) in a base plane", colearn::circle::circle_params)
