// The logistic sigmoid sigma(z) = 1 / (1 + exp(-z)): the paper's hidden and output
// activation for MNIST (SPEC.md section 1). Output slope bound f_phiM = 1/4 (SPEC.md 3).
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "colearn/error.hpp"
#include "colearn/plugin.hpp"

namespace {

void require_same_size(Eigen::Index expected, Eigen::Index got, const char* argument) {
  if (expected != got)
    throw colearn::Error("sigmoid: wrong argument size for " + std::string(argument) + ": expected " +
                         std::to_string(expected) + ", got " + std::to_string(got));
}

/// s = sigma(z) = 1 / (1 + exp(-z)), elementwise (z and s may alias). This form keeps full
/// relative precision in the lower tail (sigma(-30) ~ 9.4e-14, where 0.5*tanh(z/2)+0.5
/// cancels to a few digits), which the derivative s(1-s) then inherits. z is clamped
/// from below where sigma is already under the smallest normal number (float -87,
/// double -708), so exp(-z) never overflows and no FE_OVERFLOW is raised.
template <class Scalar>
void sigmoid_value(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                   Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> s) {
  require_same_size(z.size(), s.size(), "s");
  const Scalar lowest = std::is_same<Scalar, float>::value ? Scalar(-87) : Scalar(-708);
  s.array() = (Scalar(1) + (-z.array().max(lowest)).exp()).inverse();
}

/// ds = sigma'(z) = s (1 - s), from the output alone (z unused).
template <class Scalar>
void sigmoid_derivative(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                        const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& s,
                        Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> ds) {
  require_same_size(s.size(), z.size(), "z");
  require_same_size(s.size(), ds.size(), "ds");
  ds.array() = s.array() * (Scalar(1) - s.array());
}

class Sigmoid final : public colearn::Activation {
 public:
  Sigmoid(const colearn::Params& /*params*/, const colearn::HostContext& /*context*/) {}

  void value(const Eigen::Ref<const Eigen::VectorXf>& z, Eigen::Ref<Eigen::VectorXf> s) const override {
    sigmoid_value<float>(z, s);
  }
  void value(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> s) const override {
    sigmoid_value<double>(z, s);
  }
  void derivative(const Eigen::Ref<const Eigen::VectorXf>& z, const Eigen::Ref<const Eigen::VectorXf>& s,
                  Eigen::Ref<Eigen::VectorXf> ds) const override {
    sigmoid_derivative<float>(z, s, ds);
  }
  void derivative(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& s,
                  Eigen::Ref<Eigen::VectorXd> ds) const override {
    sigmoid_derivative<double>(z, s, ds);
  }
  /// max s(1-s) = 1/4 at z = 0.
  double slope_bound() const override { return 0.25; }
  std::string describe() const override { return "sigmoid"; }
};

colearn::ParamSpecs sigmoid_params() { return {}; }

}  // namespace

COLEARN_PLUGIN(colearn::Activation, Sigmoid, "sigmoid", "1.0.0", "logistic function 1/(1+exp(-z))", sigmoid_params)
