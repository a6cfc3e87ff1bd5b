// The `lissajous` trajectory: a Lissajous curve in a base plane, by default the figure
// eight (frequencies 1 : 2). See README.md.
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "colearn/plugin.hpp"
#include "colearn/trajectory_centre.hpp"

namespace colearn::lissajous {
namespace {

ParamSpecs lissajous_params() {
  ParamSpecs specs = centred_trajectory_params();
  specs.push_back(ParamSpec::real("amplitude_u", 0.1, "amplitude A_u along the plane's first axis").min(0.0).with_unit("m"));
  specs.push_back(ParamSpec::real("amplitude_v", 0.05, "amplitude A_v along the plane's second axis").min(0.0).with_unit("m"));
  specs.push_back(ParamSpec::integer("frequency_u", 1, "whole turns n_u along u per period").min(1));
  specs.push_back(ParamSpec::integer("frequency_v", 2, "whole turns n_v along v per period (1 : 2 is a figure eight)").min(1));
  specs.push_back(ParamSpec::real("period", 20.0, "time after which the curve repeats").min(0.0, true).with_unit("s"));
  return specs;
}

/// x_d(t) = centre + A_u sin(n_u w t) u + A_v sin(n_v w t) v, w = 2 pi / period. Starts
/// at the centre, where the figure eight crosses itself.
class Lissajous final : public Trajectory {
 public:
  Lissajous(const Params& params, const HostContext&)
      : placement_(params),
        amplitude_u_(params.get_real("amplitude_u")),
        amplitude_v_(params.get_real("amplitude_v")),
        frequency_u_(static_cast<double>(params.get_int("frequency_u"))),
        frequency_v_(static_cast<double>(params.get_int("frequency_v"))),
        period_(params.get_real("period")) {
    if (amplitude_u_ == 0.0 && amplitude_v_ == 0.0)
      throw ConfigError("amplitude_u", "a positive amplitude on at least one axis (both are 0: the path is a point)");
  }

  void setup(const Plant& plant) override {
    placement_.setup(plant);
    centre_ = placement_.centre();
  }

  void at(double t, Eigen::Ref<Eigen::VectorXd> position, Eigen::Ref<Eigen::VectorXd> velocity) const override {
    constexpr double two_pi = 6.28318530717958647692;
    const double w_u = frequency_u_ * two_pi / period_, w_v = frequency_v_ * two_pi / period_;
    const int u = placement_.u(), v = placement_.v();
    position = centre_;
    position(u) += amplitude_u_ * std::sin(w_u * t);
    position(v) += amplitude_v_ * std::sin(w_v * t);
    velocity.setZero();
    velocity(u) = amplitude_u_ * w_u * std::cos(w_u * t);
    velocity(v) = amplitude_v_ * w_v * std::cos(w_v * t);
  }

  void start_guess(Eigen::Ref<Eigen::VectorXd> q) const override { q = placement_.start_guess(); }

  std::string describe() const override {
    return fmt::format("lissajous: centre ({:.4f}, {:.4f}, {:.4f}) m, amplitudes {} m and {} m, frequencies {} : {}, "
                       "period {} s, plane {}",
                       centre_(0), centre_(1), centre_(2), amplitude_u_, amplitude_v_, frequency_u_, frequency_v_,
                       period_, placement_.plane());
  }

 private:
  CentredPlacement placement_;
  double amplitude_u_, amplitude_v_, frequency_u_, frequency_v_, period_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
};

}  // namespace
}  // namespace colearn::lissajous

COLEARN_PLUGIN(colearn::Trajectory, colearn::lissajous::Lissajous, "lissajous", "1.0.0",
               "a Lissajous curve c + A_u sin(n_u wt) u + A_v sin(n_v wt) v (default: a figure eight)",
               colearn::lissajous::lissajous_params)
