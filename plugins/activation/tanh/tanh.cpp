// The hyperbolic tangent sigma(z) = tanh(z). Output slope bound f_phiM = 1 (SPEC.md 3).
#include <string>

#include <Eigen/Core>

#include "colearn/error.hpp"
#include "colearn/plugin.hpp"

namespace {

void require_same_size(Eigen::Index expected, Eigen::Index got, const char* argument) {
  if (expected != got)
    throw colearn::Error("tanh: wrong argument size for " + std::string(argument) + ": expected " +
                         std::to_string(expected) + ", got " + std::to_string(got));
}

/// s = tanh(z), elementwise (z and s may alias). tanh saturates to +-1, never overflows.
template <class Scalar>
void tanh_value(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> s) {
  require_same_size(z.size(), s.size(), "s");
  s.array() = z.array().tanh();
}

/// ds = 1 - s^2, from the output alone (z unused).
template <class Scalar>
void tanh_derivative(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                     const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& s,
                     Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> ds) {
  require_same_size(s.size(), z.size(), "z");
  require_same_size(s.size(), ds.size(), "ds");
  ds.array() = Scalar(1) - s.array().square();
}

class Tanh final : public colearn::Activation {
 public:
  Tanh(const colearn::Params& /*params*/, const colearn::HostContext& /*context*/) {}

  void value(const Eigen::Ref<const Eigen::VectorXf>& z, Eigen::Ref<Eigen::VectorXf> s) const override {
    tanh_value<float>(z, s);
  }
  void value(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> s) const override {
    tanh_value<double>(z, s);
  }
  void derivative(const Eigen::Ref<const Eigen::VectorXf>& z, const Eigen::Ref<const Eigen::VectorXf>& s,
                  Eigen::Ref<Eigen::VectorXf> ds) const override {
    tanh_derivative<float>(z, s, ds);
  }
  void derivative(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& s,
                  Eigen::Ref<Eigen::VectorXd> ds) const override {
    tanh_derivative<double>(z, s, ds);
  }
  /// max (1 - tanh^2) = 1 at z = 0.
  double slope_bound() const override { return 1.0; }
  std::string describe() const override { return "tanh"; }
};

colearn::ParamSpecs tanh_params() { return {}; }

}  // namespace

COLEARN_PLUGIN(colearn::Activation, Tanh, "tanh", "1.0.0", "hyperbolic tangent tanh(z)", tanh_params)
