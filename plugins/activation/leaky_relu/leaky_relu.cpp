// Leaky ReLU sigma(z) = z for z >= 0, slope * z for z < 0: the paper's alternative hidden
// activation in the robot experiment (SPEC.md 6, the chattering comparison).
#include <string>

#include <Eigen/Core>
#include <fmt/format.h>

#include "colearn/error.hpp"
#include "colearn/plugin.hpp"

namespace {

void require_same_size(Eigen::Index expected, Eigen::Index got, const char* argument) {
  if (expected != got)
    throw colearn::Error("leaky_relu: wrong argument size for " + std::string(argument) + ": expected " +
                         std::to_string(expected) + ", got " + std::to_string(got));
}

/// s = z (z >= 0), slope z (z < 0); elementwise, so z and s may alias.
template <class Scalar>
void leaky_value(Scalar slope, const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                 Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> s) {
  require_same_size(z.size(), s.size(), "s");
  s.array() = (z.array() >= Scalar(0)).select(z.array(), slope * z.array());
}

/// ds = 1 for z >= 0, slope for z < 0. At the kink z = 0 we choose 1 (the right
/// derivative), so sigma'(0) stays within the slope bound and matches s = z there.
/// Needs z: s alone cannot tell z < 0 from z >= 0 when slope = 0.
template <class Scalar>
void leaky_derivative(Scalar slope, const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& s,
                      Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> ds) {
  require_same_size(z.size(), s.size(), "s");
  require_same_size(z.size(), ds.size(), "ds");
  ds.array() = (z.array() >= Scalar(0)).select(Scalar(1), Eigen::Array<Scalar, Eigen::Dynamic, 1>::Constant(z.size(), slope));
}

class LeakyRelu final : public colearn::Activation {
 public:
  LeakyRelu(const colearn::Params& params, const colearn::HostContext& /*context*/)
      : slope_(params.get_real("slope")), slope_f_(static_cast<float>(slope_)) {
    // The host checks the declared range already; this guards direct construction.
    if (!(slope_ >= 0.0 && slope_ < 1.0)) throw colearn::ConfigError("slope", "a number in [0, 1), got " + fmt::format("{}", slope_));
  }

  void value(const Eigen::Ref<const Eigen::VectorXf>& z, Eigen::Ref<Eigen::VectorXf> s) const override {
    leaky_value<float>(slope_f_, z, s);
  }
  void value(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> s) const override {
    leaky_value<double>(slope_, z, s);
  }
  void derivative(const Eigen::Ref<const Eigen::VectorXf>& z, const Eigen::Ref<const Eigen::VectorXf>& s,
                  Eigen::Ref<Eigen::VectorXf> ds) const override {
    leaky_derivative<float>(slope_f_, z, s, ds);
  }
  void derivative(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& s,
                  Eigen::Ref<Eigen::VectorXd> ds) const override {
    leaky_derivative<double>(slope_, z, s, ds);
  }
  /// sup |sigma'| = max(1, slope); with slope in [0, 1) that is 1.
  double slope_bound() const override { return slope_ > 1.0 ? slope_ : 1.0; }
  std::string describe() const override { return fmt::format("leaky_relu(slope={})", slope_); }

 private:
  double slope_;
  float slope_f_;
};

colearn::ParamSpecs leaky_relu_params() {
  return {colearn::ParamSpec::real("slope", 0.01, "gradient for z < 0 (0 gives the plain ReLU)")
              .min(0.0)
              .max(1.0, /*exclusive=*/true)};
}

}  // namespace

COLEARN_PLUGIN(colearn::Activation, LeakyRelu, "leaky_relu", "1.0.0",
               "leaky ReLU: z for z >= 0, slope*z below", leaky_relu_params)
