// The logistic sigmoid sigma(z) = 1 / (1 + exp(-z)): the paper's hidden and output
// activation for MNIST (SPEC.md section 1). Output slope bound f_phiM = 1/4 (SPEC.md 3).
#include <string>
#include <type_traits>

#include "colearn/elementwise_activation.hpp"
#include "colearn/plugin.hpp"

namespace {

class Sigmoid final : public colearn::ElementwiseActivation<Sigmoid> {
 public:
  Sigmoid(const colearn::Params& /*params*/, const colearn::HostContext& /*context*/) {}

  /// s = 1 / (1 + exp(-z)), elementwise (z and s may alias). This form keeps full
  /// relative precision in the lower tail (sigma(-30) ~ 9.4e-14, where 0.5*tanh(z/2)+0.5
  /// cancels to a few digits), which the derivative s(1-s) then inherits. z is clamped
  /// from below where sigma is already under the smallest normal number (float -87,
  /// double -708), so exp(-z) never overflows and no FE_OVERFLOW is raised.
  template <class S>
  void compute_value(const ConstVec<S>& z, Vec<S> s) const {
    const S lowest = std::is_same<S, float>::value ? S(-87) : S(-708);
    s.array() = (S(1) + (-z.array().max(lowest)).exp()).inverse();
  }
  /// ds = s (1 - s), from the output alone (z unused).
  template <class S>
  void compute_derivative(const ConstVec<S>& /*z*/, const ConstVec<S>& s, Vec<S> ds) const {
    ds.array() = s.array() * (S(1) - s.array());
  }
  /// max s(1-s) = 1/4 at z = 0.
  double slope_bound() const override { return 0.25; }
  std::string name() const override { return "sigmoid"; }
  std::string describe() const override { return "sigmoid"; }
};

colearn::ParamSpecs sigmoid_params() { return {}; }

}  // namespace

COLEARN_PLUGIN(colearn::Activation, Sigmoid, "sigmoid", "1.0.0", "logistic function 1/(1+exp(-z))", sigmoid_params)
