// softsign(z) = z / (1 + |z|): a bounded activation with polynomial tails.
#pragma once

#include <string>

#include "colearn/params.hpp"
#include "colearn/plugin.hpp"

namespace softsign {

class Softsign final : public colearn::Activation {
 public:
  Softsign(const colearn::Params& params, const colearn::HostContext& context);

  /// s_i = z_i / (1 + |z_i|); z and s have the same size n and may alias.
  void value(const Eigen::Ref<const Eigen::VectorXf>& z, Eigen::Ref<Eigen::VectorXf> s) const override;
  void value(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> s) const override;
  /// ds_i = 1 / (1 + |z_i|)^2 = (1 - |s_i|)^2, from the already computed s.
  void derivative(const Eigen::Ref<const Eigen::VectorXf>& z, const Eigen::Ref<const Eigen::VectorXf>& s,
                  Eigen::Ref<Eigen::VectorXf> ds) const override;
  void derivative(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& s,
                  Eigen::Ref<Eigen::VectorXd> ds) const override;
  /// sup |softsign'| = 1, at z = 0.
  double slope_bound() const override { return 1.0; }
  std::string name() const override { return "softsign"; }
  std::string describe() const override { return "softsign"; }
};

colearn::ParamSpecs softsign_params();

}  // namespace softsign
