// The constant spec of the SGD backpropagation baseline (SPEC.md section 5): what the
// user chose, read and cross-checked once from Params. Everything a step writes lives in
// the network state (sgd_network.hpp), built from this spec at setup().
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colearn/params.hpp"

namespace colearn::sgd {

/// The loss a step descends (per sample; a mini-batch averages it).
enum class Loss {
  /// Binary cross-entropy summed over the outputs, sigmoid outputs only:
  ///     l = -sum_i [ y_i log yhat_i + (1 - y_i) log(1 - yhat_i) ],  output delta = yhat - y.
  CrossEntropy,
  /// l = 0.5 ||yhat - y||^2,  output delta = (yhat - y) .* phi_o'(z).
  SquaredError,
};

/// How the weights are drawn at setup (biases: see README.md).
enum class Init {
  GlorotSigmoid,  // U(-r, r), r = 4 sqrt(6 / (fan_in + fan_out)); biases 0
  Glorot,         // U(-r, r), r = sqrt(6 / (fan_in + fan_out)); biases 0
  UniformFanIn,   // U(-r, r), r = 1 / sqrt(fan_in) for weights and biases (PyTorch nn.Linear)
};

enum class Precision { Float, Double };

const char* to_string(Loss loss);
const char* to_string(Init init);
const char* to_string(Precision precision);

struct SgdSpec {
  std::vector<Eigen::Index> hidden;                // widths of the hidden layers, each >= 1
  std::vector<ActivationPtr> hidden_activations;   // one per hidden layer (a single one is repeated)
  ActivationPtr output_activation;
  Loss loss = Loss::CrossEntropy;
  double learning_rate = 0.1;                      // > 0
  std::int64_t batch_size = 1;                     // 1: per-sample updates
  bool bias = true;
  Init init = Init::UniformFanIn;
  Precision precision = Precision::Float;
  double momentum = 0.0;      // in [0, 1): v <- momentum v + g, w <- w - lr v (PyTorch's SGD)
  double weight_decay = 0.0;  // >= 0: g <- g + weight_decay w (weights and biases, as PyTorch)

  /// Reads and cross-checks `params` (declared by sgd_param_specs()). Throws ConfigError
  /// naming the parameter when a rule across parameters is broken.
  static SgdSpec from_params(const Params& params);
};

/// The declared parameters: names, types, defaults, ranges and one-line docs.
ParamSpecs sgd_param_specs();

}  // namespace colearn::sgd
