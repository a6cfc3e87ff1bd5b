// The collaborative end-to-end learner (paper: Li & Cheah, "An Analytic End-to-End Deep
// Learning Algorithm based on Collaborative Learning"; SPEC.md sections 1-3 and 6).
//
// m sub-systems share the hidden layers W_1..W_m; sub-system j is the two-layer net
// (W_j, V_j) fed by x_j, with its own head y_hat_j = phi_o(V_j s_j). A collaborative layer
// W_n combines the heads. Per sample, all from step-k weights (laws 14-16):
//     W_j += alpha_j  S_j V_j^T L_j e_j x_j^T
//     V_j += alphaV_j L_j e_j s_j^T
//     W_n += alpha_n  L_n e_n phi_sub^T
// with L = l(k) I, l(k) = min(l0, kappa 2 / (f_phiM alpha d(k))) (SPEC.md section 3).
//
// Spec apart from state: CollaborativeSpec is read once from Params; setup() builds an
// engine (float or double) holding every buffer; step() and predict() allocate nothing.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "colearn/learner.hpp"
#include "colearn/params.hpp"
#include "colearn/plugin.hpp"

namespace colearn::collaborative {

/// Which norm of V_j S_j enters d_j(k) (SPEC.md section 3).
enum class GainNorm {
  Spectral,   // ||V_j S_j||_2, bounded from above (tight; default)
  Frobenius,  // ||V_j S_j||_F (valid, looser: smaller gains)
  Off,        // gain not bounded at all: l = l0 (the margin still reports the true condition)
};
const char* to_string(GainNorm norm);

enum class InitScheme {
  GlorotSigmoid,  // U(+-4 sqrt(6 / (fan_in + fan_out)))
  Glorot,         // U(+-sqrt(6 / (fan_in + fan_out)))
  UniformFanIn,   // U(-1, 1) / sqrt(fan_in)
};

/// The gain settings of one phase (pretrain, finetune or online).
struct PhaseGains {
  double l0 = 0.01;     // gain a step starts from (paper: 0.01 MNIST, 0.05 robot)
  double kappa = 0.5;   // safety factor in (0, 1) on the convergence bound
  GainNorm norm = GainNorm::Spectral;
  double alpha = 1.0;    // alpha_j of law (14); 0 freezes W_j (pretraining)
  double alpha_v = 1.0;  // alpha_j^> of law (15)
  double alpha_n = 1.0;  // alpha_n of law (16)
  /// Squarings t in ||V S||_2^2 <= tr(G^(2^t))^(1/2^t): a provable upper bound whose
  /// overestimate is at most rank^(1/2^t) (t = 4, rank 10: at most 15.5 % in ||.||^2).
  int power_iterations = 4;
};

enum class PhaseId { Pretrain = 0, Finetune = 1, Online = 2 };

struct CollaborativeSpec {
  std::vector<Eigen::Index> hidden;                // h_1..h_m
  std::vector<ActivationPtr> hidden_activations;   // sigma_j, one per hidden layer
  ActivationPtr output_activation;                 // phi_o of every head
  ActivationPtr collab_activation;                 // phi_c of the collaborative layer
  bool bias = true;                                // constant 1 appended to every layer's input
  InitScheme init = InitScheme::GlorotSigmoid;
  std::vector<double> init_scale;                  // per hidden layer, multiplies the W_j limit
  bool use_double = false;                         // precision: double (else float)
  bool skip_zero_inputs = false;                   // skip W_j columns whose input is exactly 0
  bool fuse_updates = true;                        // defer W_j's rank-1 update into the next forward
  std::array<PhaseGains, 3> phases;                // indexed by PhaseId

  Eigen::Index layers() const { return static_cast<Eigen::Index>(hidden.size()); }
};

/// The declared parameters (see README.md in this folder).
ParamSpecs collaborative_param_specs();
/// Reads and cross-checks validated Params; throws ConfigError naming the parameter.
CollaborativeSpec spec_from_params(const Params& params);

/// The precision-specific engine (defined in the .cpp): one virtual call per step.
class Engine;

class CollaborativeLearner final : public Learner {
 public:
  CollaborativeLearner(const Params& params, const HostContext& context);
  explicit CollaborativeLearner(CollaborativeSpec spec);
  ~CollaborativeLearner() override;

  void setup(const ProblemShape& shape, std::uint64_t seed) override;
  std::vector<std::string> output_names() const override;
  std::size_t control_output() const override;
  std::vector<std::string> phases() const override;
  void begin_phase(const std::string& phase) override;
  void end_epoch() override;
  const std::vector<DiagnosticSpec>& diagnostics() const override;
  StepStatus step(const TrainingSample& sample, Eigen::Ref<Eigen::VectorXd> diagnostics_out) override;
  void predict(const Eigen::Ref<const Eigen::VectorXd>& input, Eigen::Ref<Eigen::MatrixXd> outputs) override;
  void save(std::ostream& out) const override;

  const CollaborativeSpec& spec() const { return spec_; }
  PhaseId phase() const { return phase_; }
  /// A copy of a weight matrix in double, pending updates applied: "W1".."Wm" (h_j x
  /// (n_{j-1}+b)), "V1".."Vm" (output_dim x (h_j+b)), "Wn" (output_dim x (m output_dim + b)).
  /// For tests and tools; allocates.
  Eigen::MatrixXd weights(const std::string& name) const;

 private:
  CollaborativeSpec spec_;
  ProblemShape shape_;
  PhaseId phase_ = PhaseId::Finetune;
  std::vector<DiagnosticSpec> diagnostics_;
  std::unique_ptr<Engine> engine_;
};

}  // namespace colearn::collaborative
