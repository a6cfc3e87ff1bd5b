// The identity sigma(z) = z: linear heads (the robot's Jacobian outputs, SPEC.md 6).
// Output slope bound f_phiM = 1 (SPEC.md 3).
#include <string>

#include <Eigen/Core>

#include "colearn/error.hpp"
#include "colearn/plugin.hpp"

namespace {

void require_same_size(Eigen::Index expected, Eigen::Index got, const char* argument) {
  if (expected != got)
    throw colearn::Error("identity: wrong argument size for " + std::string(argument) + ": expected " +
                         std::to_string(expected) + ", got " + std::to_string(got));
}

/// s = z; nothing to do when they are the same buffer.
template <class Scalar>
void identity_value(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                    Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> s) {
  require_same_size(z.size(), s.size(), "s");
  if (s.data() != z.data()) s = z;
}

/// ds = 1.
template <class Scalar>
void identity_derivative(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                         const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& s,
                         Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> ds) {
  require_same_size(s.size(), z.size(), "z");
  require_same_size(s.size(), ds.size(), "ds");
  ds.setOnes();
}

class Identity final : public colearn::Activation {
 public:
  Identity(const colearn::Params& /*params*/, const colearn::HostContext& /*context*/) {}

  void value(const Eigen::Ref<const Eigen::VectorXf>& z, Eigen::Ref<Eigen::VectorXf> s) const override {
    identity_value<float>(z, s);
  }
  void value(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> s) const override {
    identity_value<double>(z, s);
  }
  void derivative(const Eigen::Ref<const Eigen::VectorXf>& z, const Eigen::Ref<const Eigen::VectorXf>& s,
                  Eigen::Ref<Eigen::VectorXf> ds) const override {
    identity_derivative<float>(z, s, ds);
  }
  void derivative(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& s,
                  Eigen::Ref<Eigen::VectorXd> ds) const override {
    identity_derivative<double>(z, s, ds);
  }
  double slope_bound() const override { return 1.0; }
  std::string describe() const override { return "identity"; }
};

colearn::ParamSpecs identity_params() { return {}; }

}  // namespace

COLEARN_PLUGIN(colearn::Activation, Identity, "identity", "1.0.0", "identity (linear) z", identity_params)
