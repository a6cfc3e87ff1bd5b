#include "softsign.hpp"

#include "colearn/error.hpp"

namespace softsign {

namespace {
void require_same_size(Eigen::Index expected, Eigen::Index got, const char* argument) {
  if (expected != got)
    throw colearn::Error("softsign: wrong argument size for " + std::string(argument) + ": expected " +
                         std::to_string(expected) + ", got " + std::to_string(got));
}

template <class Scalar>
void softsign_value(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                    Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> s) {
  require_same_size(z.size(), s.size(), "s");
  s.array() = z.array() / (Scalar(1) + z.array().abs());
}

template <class Scalar>
void softsign_derivative(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                         const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& s,
                         Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> ds) {
  require_same_size(s.size(), z.size(), "z");
  require_same_size(s.size(), ds.size(), "ds");
  ds.array() = (Scalar(1) - s.array().abs()).square();
}
}  // namespace

colearn::ParamSpecs softsign_params() { return {}; }

Softsign::Softsign(const colearn::Params&, const colearn::HostContext&) {}

void Softsign::value(const Eigen::Ref<const Eigen::VectorXf>& z, Eigen::Ref<Eigen::VectorXf> s) const {
  softsign_value<float>(z, s);
}
void Softsign::value(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> s) const {
  softsign_value<double>(z, s);
}
void Softsign::derivative(const Eigen::Ref<const Eigen::VectorXf>& z, const Eigen::Ref<const Eigen::VectorXf>& s,
                          Eigen::Ref<Eigen::VectorXf> ds) const {
  softsign_derivative<float>(z, s, ds);
}
void Softsign::derivative(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& s,
                          Eigen::Ref<Eigen::VectorXd> ds) const {
  softsign_derivative<double>(z, s, ds);
}

}  // namespace softsign

// The test program compiles this file too, without the registration (one entry per library).
#ifndef SOFTSIGN_NO_REGISTRATION
COLEARN_PLUGIN(colearn::Activation, softsign::Softsign, "softsign", "1.0.0", "softsign z/(1+|z|), an out-of-tree example",
               softsign::softsign_params)
#endif
