// Leaky ReLU sigma(z) = z for z >= 0, slope * z for z < 0: the paper's alternative hidden
// activation in the robot experiment (SPEC.md 6, the chattering comparison).
#include <string>
#include <type_traits>

#include <fmt/format.h>

#include "colearn/elementwise_activation.hpp"
#include "colearn/plugin.hpp"

namespace {

class LeakyRelu final : public colearn::ElementwiseActivation<LeakyRelu> {
 public:
  LeakyRelu(const colearn::Params& params, const colearn::HostContext& /*context*/)
      : slope_(params.get_real("slope")), slope_f_(static_cast<float>(slope_)) {
    // The host checks the declared range already; this guards direct construction.
    if (!(slope_ >= 0.0 && slope_ < 1.0))
      throw colearn::ConfigError("slope", "a number in [0, 1), got " + fmt::format("{}", slope_));
  }

  /// s = z (z >= 0), slope z (z < 0); elementwise, so z and s may alias.
  template <class S>
  void compute_value(const ConstVec<S>& z, Vec<S> s) const {
    s.array() = (z.array() >= S(0)).select(z.array(), slope<S>() * z.array());
  }
  /// ds = 1 for z >= 0, slope for z < 0. At the kink z = 0 we choose 1 (the right
  /// derivative), so sigma'(0) stays within the slope bound and matches s = z there.
  /// Needs z: s alone cannot tell z < 0 from z >= 0 when slope = 0.
  template <class S>
  void compute_derivative(const ConstVec<S>& z, const ConstVec<S>& /*s*/, Vec<S> ds) const {
    ds.array() = (z.array() >= S(0)).select(S(1), Eigen::Array<S, Eigen::Dynamic, 1>::Constant(z.size(), slope<S>()));
  }
  /// sup |sigma'| = max(1, slope); with slope in [0, 1) that is 1.
  double slope_bound() const override { return slope_ > 1.0 ? slope_ : 1.0; }
  std::string name() const override { return "leaky_relu"; }
  std::string describe() const override { return fmt::format("leaky_relu(slope={})", slope_); }

 private:
  template <class S>
  S slope() const {
    if constexpr (std::is_same<S, float>::value) return slope_f_;
    else return slope_;
  }
  double slope_;
  float slope_f_;
};

colearn::ParamSpecs leaky_relu_params() {
  return {colearn::ParamSpec::real("slope", 0.01, "gradient for z < 0 (0 gives the plain ReLU)")
              .min(0.0)
              .max(1.0, /*exclusive=*/true)};
}

}  // namespace

COLEARN_PLUGIN(colearn::Activation, LeakyRelu, "leaky_relu", "1.0.0", "leaky ReLU: z for z >= 0, slope*z below",
               leaky_relu_params)
