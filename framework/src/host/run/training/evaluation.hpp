// Evaluation of a learner on one split: accuracy (argmax vs label) and MSE per output.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "colearn/dataset.hpp"
#include "colearn/learner.hpp"

namespace colearn::host::run {

/// Per output o (column o of the learner's predict()): accuracy (classification only)
/// and mean squared error, MSE_o = 1/(N * target_dim) * sum_k ||y_k - y_hat_ok||^2, where
/// y_hat_ok is the output itself, or reshape(output, target_dim, r) * regressor_k when the
/// shape has a regressor (SPEC.md 6, eq. 42).
class Evaluator {
 public:
  Evaluator(const ProblemShape& shape, std::size_t outputs);

  /// Evaluates the first `count` samples of `split`. Allocates nothing.
  void evaluate(Learner& learner, const Dataset& dataset, Split split, std::size_t count);

  const Eigen::VectorXd& accuracy() const { return accuracy_; }  // (outputs), NaN for regression
  const Eigen::VectorXd& mse() const { return mse_; }            // (outputs)

 private:
  ProblemShape shape_;
  Eigen::VectorXd input_, target_, regressor_, prediction_;
  Eigen::MatrixXd outputs_;  // (output_dim x outputs)
  Eigen::VectorXd accuracy_, mse_;
};

}  // namespace colearn::host::run
