// The hyperbolic tangent sigma(z) = tanh(z). Output slope bound f_phiM = 1 (SPEC.md 3).
#include <string>

#include "colearn/elementwise_activation.hpp"
#include "colearn/plugin.hpp"

namespace {

class Tanh final : public colearn::ElementwiseActivation<Tanh> {
 public:
  Tanh(const colearn::Params& /*params*/, const colearn::HostContext& /*context*/) {}

  /// s = tanh(z), elementwise (z and s may alias). tanh saturates to +-1, never overflows.
  template <class S>
  void compute_value(const ConstVec<S>& z, Vec<S> s) const {
    s.array() = z.array().tanh();
  }
  /// ds = 1 - s^2, from the output alone (z unused).
  template <class S>
  void compute_derivative(const ConstVec<S>& /*z*/, const ConstVec<S>& s, Vec<S> ds) const {
    ds.array() = S(1) - s.array().square();
  }
  /// max (1 - tanh^2) = 1 at z = 0.
  double slope_bound() const override { return 1.0; }
  std::string name() const override { return "tanh"; }
  std::string describe() const override { return "tanh"; }
};

colearn::ParamSpecs tanh_params() { return {}; }

}  // namespace

COLEARN_PLUGIN(colearn::Activation, Tanh, "tanh", "1.0.0", "hyperbolic tangent tanh(z)", tanh_params)
