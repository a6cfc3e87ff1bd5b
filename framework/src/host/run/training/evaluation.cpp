#include "host/run/training/evaluation.hpp"

#include <limits>

namespace colearn::host::run {

Evaluator::Evaluator(const ProblemShape& shape, std::size_t outputs)
    : shape_(shape),
      input_(shape.input_dim),
      target_(shape.target_dim),
      regressor_(shape.regressor_dim),
      prediction_(shape.target_dim),
      outputs_(shape.output_dim(), static_cast<Eigen::Index>(outputs)),
      accuracy_(static_cast<Eigen::Index>(outputs)),
      mse_(static_cast<Eigen::Index>(outputs)) {}

void Evaluator::evaluate(Learner& learner, const Dataset& dataset, Split split, std::size_t count) {
  const Eigen::Index outputs = outputs_.cols();
  const bool classification = shape_.num_classes > 0;
  accuracy_.setZero();
  mse_.setZero();
  for (std::size_t i = 0; i < count; ++i) {
    dataset.input(split, i, input_);
    dataset.target(split, i, target_);
    if (shape_.regressor_dim > 0) dataset.regressor(split, i, regressor_);
    const int label = classification ? dataset.label(split, i) : -1;
    learner.predict(input_, outputs_);
    for (Eigen::Index o = 0; o < outputs; ++o) {
      if (shape_.regressor_dim > 0) {
        const Eigen::Map<const Eigen::MatrixXd> jacobian(outputs_.col(o).data(), shape_.target_dim,
                                                         shape_.regressor_dim);
        prediction_.noalias() = jacobian * regressor_;
      } else {
        prediction_ = outputs_.col(o);
      }
      mse_(o) += (target_ - prediction_).squaredNorm();
      if (classification) {
        Eigen::Index predicted = 0;
        prediction_.maxCoeff(&predicted);
        if (predicted == label) accuracy_(o) += 1.0;
      }
    }
  }
  const double n = static_cast<double>(count);
  mse_ /= n * static_cast<double>(shape_.target_dim);
  if (classification) accuracy_ /= n;
  else accuracy_.setConstant(std::numeric_limits<double>::quiet_NaN());
}

}  // namespace colearn::host::run
