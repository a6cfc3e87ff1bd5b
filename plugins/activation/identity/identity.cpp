// The identity sigma(z) = z: linear heads (the robot's Jacobian outputs, SPEC.md 6).
// Output slope bound f_phiM = 1 (SPEC.md 3).
#include <string>

#include "colearn/elementwise_activation.hpp"
#include "colearn/plugin.hpp"

namespace {

class Identity final : public colearn::ElementwiseActivation<Identity> {
 public:
  Identity(const colearn::Params& /*params*/, const colearn::HostContext& /*context*/) {}

  /// s = z; nothing to do when they are the same buffer.
  template <class S>
  void compute_value(const ConstVec<S>& z, Vec<S> s) const {
    if (s.data() != z.data()) s = z;
  }
  /// ds = 1.
  template <class S>
  void compute_derivative(const ConstVec<S>& /*z*/, const ConstVec<S>& /*s*/, Vec<S> ds) const {
    ds.setOnes();
  }
  double slope_bound() const override { return 1.0; }
  std::string name() const override { return "identity"; }
  std::string describe() const override { return "identity"; }
};

colearn::ParamSpecs identity_params() { return {}; }

}  // namespace

COLEARN_PLUGIN(colearn::Activation, Identity, "identity", "1.0.0", "identity (linear) z", identity_params)
