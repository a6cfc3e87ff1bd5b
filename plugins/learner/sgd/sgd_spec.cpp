// Parameters of the sgd learner and their cross-checks.
#include "sgd_spec.hpp"

#include <fmt/format.h>

namespace colearn::sgd {

const EnumNames<Loss>& loss_names() {
  static const EnumNames<Loss> names{{"cross_entropy", Loss::CrossEntropy}, {"squared_error", Loss::SquaredError}};
  return names;
}

const EnumNames<Precision>& precision_names() {
  static const EnumNames<Precision> names{{"float", Precision::Float}, {"double", Precision::Double}};
  return names;
}

const char* to_string(Loss loss) { return loss_names().name(loss); }
const char* to_string(Precision precision) { return precision_names().name(precision); }

ParamSpecs sgd_param_specs() {
  return {
      ParamSpec::int_list("hidden", {150}, "widths of the hidden layers, input side first (784-150-10: [150])")
          .min(1)
          .required_non_empty(),
      ParamSpec::activation_list("hidden_activation", "sigmoid",
                                 "activation of the hidden layers: one for all, or one per hidden layer"),
      ParamSpec::activation("output_activation", "sigmoid", "activation of the output layer"),
      ParamSpec::string("loss", "cross_entropy",
                        "cross_entropy (sigmoid outputs, binary cross-entropy summed over outputs, delta yhat - y) "
                        "or squared_error (0.5 ||yhat - y||^2, delta (yhat - y) phi'(z))")
          .one_of(loss_names().names()),
      ParamSpec::real("learning_rate", 0.1, "step size of w <- w - learning_rate * gradient").min(0.0, true),
      ParamSpec::integer("batch_size", 1,
                         "samples per update: 1 updates after every sample; B > 1 averages the gradient of B "
                         "samples (a partial batch is applied at the end of each epoch)")
          .min(1),
      ParamSpec::boolean("bias", true, "a bias vector per layer"),
      ParamSpec::string("init", "uniform_fan_in",
                        "weight initialisation: uniform_fan_in U(-1,1)/sqrt(fan_in) as PyTorch nn.Linear; "
                        "glorot U(+-sqrt(6/(fan_in+fan_out))); glorot_sigmoid 4x that")
          .one_of(weight_init_names().names()),
      ParamSpec::string("precision", "float", "arithmetic of weights and buffers").one_of(precision_names().names()),
      ParamSpec::real("momentum", 0.0, "heavy-ball momentum mu: v <- mu v + g, w <- w - learning_rate v")
          .min(0.0)
          .max(1.0, true),
      ParamSpec::real("weight_decay", 0.0, "L2 penalty: g <- g + weight_decay w (weights and biases)").min(0.0),
      ParamSpec::string("update", "sequential",
                        "sequential: W_1 updated after every sample; deferred: W_1's last deferred_rank rank-1 "
                        "updates kept pending, each forward from the stored W_1 plus their dot products, applied "
                        "as one rank-P pass (same mathematics, other rounding; batch_size 1 without momentum or "
                        "weight decay only)")
          .one_of({"sequential", "deferred"}),
      ParamSpec::integer("deferred_rank", 8, "P of update: deferred: rank-1 updates of W_1 applied per pass")
          .min(1)
          .max(64),
  };
}

SgdSpec SgdSpec::from_params(const Params& params) {
  SgdSpec spec;
  for (std::int64_t width : params.get_int_list("hidden")) {
    if (width < 1) throw ConfigError("hidden", fmt::format("widths >= 1, got {}", width));
    spec.hidden.push_back(static_cast<Eigen::Index>(width));
  }
  if (spec.hidden.empty()) throw ConfigError("hidden", "at least one hidden layer");

  const std::vector<ActivationPtr>& hidden_activations = params.get_activation_list("hidden_activation");
  if (hidden_activations.size() == 1) {
    spec.hidden_activations.assign(spec.hidden.size(), hidden_activations.front());
  } else if (hidden_activations.size() == spec.hidden.size()) {
    spec.hidden_activations = hidden_activations;
  } else {
    throw ConfigError("hidden_activation",
                      fmt::format("one activation for all hidden layers or one per hidden layer ({}), got {}",
                                  spec.hidden.size(), hidden_activations.size()));
  }
  for (const ActivationPtr& activation : spec.hidden_activations)
    if (!activation) throw ConfigError("hidden_activation", "an activation plugin (got none)");
  spec.output_activation = params.get_activation("output_activation");
  if (!spec.output_activation) throw ConfigError("output_activation", "an activation plugin (got none)");

  spec.loss = loss_names().get(params, "loss");
  if (spec.loss == Loss::CrossEntropy && spec.output_activation->name() != "sigmoid") {
    // The delta yhat - y is the cross-entropy gradient only for logistic outputs.
    throw ConfigError("loss", fmt::format("output_activation sigmoid for loss cross_entropy (got '{}'); use "
                                          "loss: squared_error with other output activations",
                                          spec.output_activation->describe()));
  }

  spec.learning_rate = params.get_real("learning_rate");
  if (!(spec.learning_rate > 0.0)) throw ConfigError("learning_rate", "a number > 0");
  spec.batch_size = params.get_int("batch_size");
  if (spec.batch_size < 1) throw ConfigError("batch_size", "an integer >= 1");
  spec.bias = params.get_bool("bias");

  spec.init = weight_init_names().get(params, "init");
  spec.precision = precision_names().get(params, "precision");

  spec.momentum = params.get_real("momentum");
  if (!(spec.momentum >= 0.0 && spec.momentum < 1.0)) throw ConfigError("momentum", "a number in [0, 1)");
  spec.weight_decay = params.get_real("weight_decay");
  if (!(spec.weight_decay >= 0.0)) throw ConfigError("weight_decay", "a number >= 0");
  spec.deferred_update = params.get_string("update") == "deferred";
  spec.deferred_rank = params.get_int("deferred_rank");
  if (spec.deferred_update && (spec.batch_size != 1 || spec.momentum != 0.0 || spec.weight_decay != 0.0))
    throw ConfigError("update", fmt::format("deferred needs the per-sample path: batch_size 1, momentum 0 and "
                                            "weight_decay 0 (got batch_size {}, momentum {}, weight_decay {})",
                                            spec.batch_size, spec.momentum, spec.weight_decay));
  return spec;
}

}  // namespace colearn::sgd
