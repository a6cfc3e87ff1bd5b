// The fully connected network trained by backpropagation SGD (SPEC.md section 5), behind
// one small interface so that the Learner facade picks float or double once at setup()
// and every step after that is a single call into code templated on the scalar type.
//
// Layer l = 1..L (L = hidden layers + 1) maps a_{l-1} (a_0 = x, size n_0 = input_dim)
// to a_l (size n_l; n_L = target_dim):
//     z_l = W_l a_{l-1} + b_l,  a_l = phi_l(z_l)            W_l: (n_l x n_{l-1}), b_l: (n_l)
// Backpropagation, per sample:
//     delta_L     = yhat - y                     (cross_entropy, sigmoid outputs)
//                 = (yhat - y) .* phi_L'(z_L)    (squared_error)
//     delta_{l-1} = (W_l^T delta_l) .* phi_{l-1}'(z_{l-1})
//     dl/dW_l = delta_l a_{l-1}^T,  dl/db_l = delta_l
// all from the weights before the update, which is then W_l <- W_l - lr dl/dW_l.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>

#include <Eigen/Core>

#include "colearn/checkpoint.hpp"
#include "colearn/learner.hpp"
#include "sgd_spec.hpp"

namespace colearn::sgd {

/// What one step measured, for the learner's diagnostics.
struct StepRecord {
  double loss = 0.0;       // per-sample loss l (see Loss)
  double grad_norm = 0.0;  // Frobenius norm of this sample's gradient over all W_l and b_l
};

class Network {
 public:
  virtual ~Network() = default;
  /// Forward, backward and (per sample, or when a batch fills) the update. Returns
  /// NonFinite, leaving the weights untouched, when the loss or the gradient is NaN/Inf.
  /// Throws colearn::Error when the sample's sizes differ from the problem's.
  virtual StepStatus step(const TrainingSample& sample, StepRecord& record) = 0;
  /// yhat = a_L for `input` (size input_dim) into `output` (size target_dim).
  virtual void predict(const Eigen::Ref<const Eigen::VectorXd>& input, Eigen::Ref<Eigen::VectorXd> output) = 0;
  /// Applies the averaged gradient of a partly filled mini-batch (no-op if none is pending).
  virtual void flush_batch() = 0;
  /// All W_l and b_l as self-describing text, every value with enough digits to round-trip.
  virtual void save(std::ostream& out) const = 0;
  /// Every W_l and b_l, and (scope Everything) the accumulated batch and the momentum
  /// buffers: all that the next steps read (README.md, "Checkpoints").
  virtual void save_state(CheckpointWriter& out) const = 0;
  /// Restores what save_state() wrote; refuses another shape or precision, naming both.
  virtual void load_state(const CheckpointReader& in, StateScope scope) = 0;
};

/// Builds the network for `shape` with every buffer allocated and the weights drawn from
/// std::mt19937_64(seed) (README.md gives the order and the uniform transform).
std::unique_ptr<Network> make_network(const SgdSpec& spec, const ProblemShape& shape, std::uint64_t seed);

}  // namespace colearn::sgd
