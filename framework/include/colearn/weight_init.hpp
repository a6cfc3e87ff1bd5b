// colearn SDK: the initial weight distributions learners share: W ~ U(-limit, limit) with
// the limit of a named scheme, drawn with colearn/random.hpp so the numbers are the same
// on every standard library.
#pragma once

#include <cmath>
#include <random>

#include <Eigen/Core>

#include "colearn/enum_names.hpp"
#include "colearn/random.hpp"

namespace colearn {

enum class WeightInit {
  GlorotSigmoid,  // limit 4 sqrt(6 / (fan_in + fan_out)) (Glorot & Bengio's choice for logistic units)
  Glorot,         // limit sqrt(6 / (fan_in + fan_out))
  UniformFanIn,   // limit 1 / sqrt(fan_in) (PyTorch nn.Linear's default)
};

/// "glorot_sigmoid", "glorot", "uniform_fan_in": the YAML names.
inline const EnumNames<WeightInit>& weight_init_names() {
  static const EnumNames<WeightInit> names{{"glorot_sigmoid", WeightInit::GlorotSigmoid},
                                           {"glorot", WeightInit::Glorot},
                                           {"uniform_fan_in", WeightInit::UniformFanIn}};
  return names;
}

/// Half-width of U(-limit, limit) for a layer with `fan_in` inputs and `fan_out` units.
inline double weight_init_limit(WeightInit scheme, Eigen::Index fan_in, Eigen::Index fan_out) {
  const double fan_sum = static_cast<double>(fan_in + fan_out);
  switch (scheme) {
    case WeightInit::GlorotSigmoid: return 4.0 * std::sqrt(6.0 / fan_sum);
    case WeightInit::Glorot: return std::sqrt(6.0 / fan_sum);
    case WeightInit::UniformFanIn: return 1.0 / std::sqrt(static_cast<double>(fan_in));
  }
  return 0.0;
}

/// One weight of U(-limit, limit): limit * uniform_symmetric(rng).
inline double uniform_weight(std::mt19937_64& rng, double limit) { return limit * uniform_symmetric(rng); }

}  // namespace colearn
