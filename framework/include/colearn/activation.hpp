// colearn SDK: the activation plugin interface.
//
// An activation works on whole vectors: one virtual call per layer and sample, never
// per element. Both float and double are offered so learners can run in either.
#pragma once

#include <string>

#include <Eigen/Core>

#include "colearn/export.hpp"

namespace colearn {

class COLEARN_EXPORT Activation {
 public:
  virtual ~Activation() = default;

  /// s = sigma(z), elementwise. z and s have the same size; they may alias.
  virtual void value(const Eigen::Ref<const Eigen::VectorXf>& z, Eigen::Ref<Eigen::VectorXf> s) const = 0;
  virtual void value(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> s) const = 0;

  /// ds = sigma'(z), elementwise, given z and the already computed s = sigma(z)
  /// (sigmoid uses s(1-s), tanh 1-s^2; mlpack's Deriv takes the output the same way).
  /// ds may alias z or s.
  virtual void derivative(const Eigen::Ref<const Eigen::VectorXf>& z, const Eigen::Ref<const Eigen::VectorXf>& s,
                          Eigen::Ref<Eigen::VectorXf> ds) const = 0;
  virtual void derivative(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& s,
                          Eigen::Ref<Eigen::VectorXd> ds) const = 0;

  /// sup_z |sigma'(z)|: the paper's f_phiM when used as an output activation (sigmoid 1/4,
  /// tanh 1, identity 1, leaky ReLU max(1, slope)). Used by the gain rule (SPEC.md section 3).
  virtual double slope_bound() const = 0;

  /// The plugin's registered name ("leaky_relu"), as YAML files and summary.json name it.
  virtual std::string name() const = 0;

  /// Short name with parameters, e.g. "leaky_relu(slope=0.01)", for logs and plots.
  virtual std::string describe() const = 0;
};

}  // namespace colearn
