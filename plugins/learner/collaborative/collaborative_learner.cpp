// The collaborative learner: parameters, the float/double engine and laws (14)-(16).
//
// Layout and speed (docs/PERFORMANCE.md): W_j is column-major with its rows padded to a
// cache line, so column c of W_j is the contiguous vector that input x_j[c] scales. The
// rank-1 update of law (14) for sample k is deferred and fused with the forward pass of
// sample k+1: one read and one write of W_j per sample instead of two reads and a write.
// The element operations are the same in both orders, so fused and straightforward runs
// give the same numbers bit for bit (tested). V_j is row-major (its uses are row dots).
#include "collaborative_learner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <ostream>
#include <sstream>

#include "colearn/error.hpp"
#include "gain_rule.hpp"

namespace colearn::collaborative {

using Eigen::Index;

const char* to_string(GainNorm norm) {
  switch (norm) {
    case GainNorm::Spectral: return "spectral";
    case GainNorm::Frobenius: return "frobenius";
    case GainNorm::Off: return "off";
  }
  return "?";
}

namespace {

constexpr const char* kPhaseNames[3] = {"pretrain", "finetune", "online"};
constexpr int kDiagnosticsPerOutput = 5;  // gain, gain_bound, bound_active, margin, sq_error

std::string size_message(const char* what, Index expected, Index got) {
  std::ostringstream s;
  s << "collaborative learner: wrong " << what << " size: expected " << expected << ", got " << got;
  return s.str();
}

// --- the W_j column kernels --------------------------------------------------------------
// A pass visits a list of columns of W_j (length ld each, padded rows included), four at a
// time so that z and delta are loaded once per four columns. Per element the operations
// are, in column order, w <- w + delta a_c (law 14, deferred) and z <- z + w b_c (the
// forward). The fused pass, the update-only pass and the forward-only pass all apply
// exactly this sequence, so any split between them gives the same numbers bit for bit;
// a skipped column has a_c = b_c = 0, where both operations are exact no-ops.

template <class T, bool kUpdate, bool kForward>
inline void columns_pass4(T* __restrict w0, T* __restrict w1, T* __restrict w2, T* __restrict w3,
                          const T* __restrict delta, const T* a, T* __restrict z, const T* b, Index ld) {
  w0 = static_cast<T*>(__builtin_assume_aligned(w0, 64));
  w1 = static_cast<T*>(__builtin_assume_aligned(w1, 64));
  w2 = static_cast<T*>(__builtin_assume_aligned(w2, 64));
  w3 = static_cast<T*>(__builtin_assume_aligned(w3, 64));
  const T a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3];
  const T b0 = b[0], b1 = b[1], b2 = b[2], b3 = b[3];
#pragma GCC ivdep
  for (Index i = 0; i < ld; ++i) {
    T v0 = w0[i], v1 = w1[i], v2 = w2[i], v3 = w3[i];
    if constexpr (kUpdate) {
      const T d = delta[i];
      v0 = v0 + d * a0;
      v1 = v1 + d * a1;
      v2 = v2 + d * a2;
      v3 = v3 + d * a3;
      w0[i] = v0;
      w1[i] = v1;
      w2[i] = v2;
      w3[i] = v3;
    }
    if constexpr (kForward) {
      T acc = z[i];
      acc = acc + v0 * b0;
      acc = acc + v1 * b1;
      acc = acc + v2 * b2;
      acc = acc + v3 * b3;
      z[i] = acc;
    }
  }
}

template <class T, bool kUpdate, bool kForward>
inline void columns_pass1(T* __restrict w, const T* __restrict delta, T a, T* __restrict z, T b, Index ld) {
  w = static_cast<T*>(__builtin_assume_aligned(w, 64));
#pragma GCC ivdep
  for (Index i = 0; i < ld; ++i) {
    T v = w[i];
    if constexpr (kUpdate) {
      v = v + delta[i] * a;
      w[i] = v;
    }
    if constexpr (kForward) z[i] = z[i] + v * b;
  }
}

/// Applies the pass to columns cols[0..n) of W (ld rows each). a / b are the per-column
/// pending inputs (update) and inputs (forward), indexed by column.
template <class T, bool kUpdate, bool kForward>
void columns_pass(T* W, Index ld, const Index* cols, Index n, const T* delta, const T* a, T* z, const T* b) {
  Index k = 0;
  T a4[4] = {}, b4[4] = {};
  for (; k + 4 <= n; k += 4) {
    for (int q = 0; q < 4; ++q) {
      if constexpr (kUpdate) a4[q] = a[cols[k + q]];
      if constexpr (kForward) b4[q] = b[cols[k + q]];
    }
    columns_pass4<T, kUpdate, kForward>(W + cols[k] * ld, W + cols[k + 1] * ld, W + cols[k + 2] * ld,
                                        W + cols[k + 3] * ld, delta, a4, z, b4, ld);
  }
  for (; k < n; ++k)
    columns_pass1<T, kUpdate, kForward>(W + cols[k] * ld, delta, kUpdate ? a[cols[k]] : T(0), z,
                                        kForward ? b[cols[k]] : T(0), ld);
}

/// Uniform in [-limit, limit) from the top 53 bits of one mt19937_64 draw: the same
/// numbers on every standard library (std::uniform_real_distribution is not).
double uniform_symmetric(std::mt19937_64& rng, double limit) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
  return limit * (2.0 * u - 1.0);
}

}  // namespace

// --- the engine ----------------------------------------------------------------------------

class Engine {
 public:
  virtual ~Engine() = default;
  virtual StepStatus step(const TrainingSample& sample, const PhaseGains& gains,
                          Eigen::Ref<Eigen::VectorXd> diagnostics) = 0;
  virtual void predict(const Eigen::Ref<const Eigen::VectorXd>& input, Eigen::Ref<Eigen::MatrixXd> outputs) = 0;
  /// Applies every deferred W_j update.
  virtual void flush() = 0;
  virtual Eigen::MatrixXd weights(const std::string& name) = 0;
  virtual void save(std::ostream& out) = 0;
};

namespace {

template <class T>
class EngineT final : public Engine {
  using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
  using RowMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  static constexpr Index kRowPad = static_cast<Index>(64 / sizeof(T));  // one cache line

  struct Layer {
    Index inputs = 0;  // n_{j-1} + b: columns of W_j
    Index units = 0;   // h_j
    Index ld = 0;      // rows of W_j in memory (units rounded up to a cache line)
    Mat W;             // ld x inputs; rows >= units stay 0
    RowMat V;          // P x (units + b): head weights V_j (the paper's W_j^>)
    Vec z;             // ld: W_j x_j
    Vec ds;            // units: sigma_j'(W_j x_j), the diagonal of S_j
    Vec pending_delta;  // ld: alpha S_j V_j^T L_j E_j of the last step, not yet added to W_j
    bool pending = false;
    Vec head_z;         // P: V_j [s_j; 1]
    Vec gained_error;   // P: L_j E_j
    Vec head_step;      // P: alpha_v L_j E_j (a plain vector: the outer product then needs no temporary)
    Vec back;           // units: V_j^T L_j E_j (first units columns of V_j)
    RowMat vs;          // P x units: V_j S_j
    Mat gram_t;         // k x k, k = min(P, units): Gram matrix of V_j S_j
    Eigen::MatrixXd gram, work_a, work_b;
    Vec column_sq;      // units: squared norms of V_j's columns (Frobenius form)
    std::vector<Index> all_columns;     // 0..inputs-1
    std::vector<Index> active_columns;  // scratch: the columns a zero-skipping pass visits
    const Activation* sigma = nullptr;
  };

 public:
  EngineT(const CollaborativeSpec& spec, const ProblemShape& shape, std::uint64_t seed)
      : skip_zero_(spec.skip_zero_inputs),
        fuse_(spec.fuse_updates),
        bias_(spec.bias ? 1 : 0),
        input_dim_(shape.input_dim),
        target_dim_(shape.target_dim),
        regressor_dim_(shape.regressor_dim),
        out_(shape.output_dim()),
        phi_o_(spec.output_activation.get()),
        phi_c_(spec.collab_activation.get()),
        f_head_(spec.output_activation->slope_bound()),
        f_collab_(spec.collab_activation->slope_bound()) {
    const Index m = spec.layers();
    std::mt19937_64 rng(seed);
    layers_.resize(static_cast<std::size_t>(m));
    Index fan_in = input_dim_;
    for (Index l = 0; l < m; ++l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      L.units = spec.hidden[static_cast<std::size_t>(l)];
      L.inputs = fan_in + bias_;
      L.ld = (L.units + kRowPad - 1) / kRowPad * kRowPad;
      L.sigma = spec.hidden_activations[static_cast<std::size_t>(l)].get();
      L.W = Mat::Zero(L.ld, L.inputs);
      const double fan_sum = static_cast<double>(fan_in + L.units);
      double limit = 0.0;
      switch (spec.init) {
        case InitScheme::GlorotSigmoid: limit = 4.0 * std::sqrt(6.0 / fan_sum); break;
        case InitScheme::Glorot: limit = std::sqrt(6.0 / fan_sum); break;
        case InitScheme::UniformFanIn: limit = 1.0 / std::sqrt(static_cast<double>(fan_in)); break;
      }
      limit *= spec.init_scale[static_cast<std::size_t>(l)];
      for (Index c = 0; c < L.inputs; ++c)
        for (Index i = 0; i < L.units; ++i) L.W(i, c) = static_cast<T>(uniform_symmetric(rng, limit));
      fan_in = L.units;
    }
    // Heads and the collaborative layer learn from the first step: nn.Linear's default.
    for (Layer& L : layers_) {
      L.V.resize(out_, L.units + bias_);
      fill_uniform_fan_in(L.V, L.units, rng);
      L.z = Vec::Zero(L.ld);
      L.ds = Vec::Zero(L.units);
      L.pending_delta = Vec::Zero(L.ld);
      L.head_z = Vec::Zero(out_);
      L.gained_error = Vec::Zero(out_);
      L.head_step = Vec::Zero(out_);
      L.back = Vec::Zero(L.units);
      L.vs = RowMat::Zero(out_, L.units);
      const Index k = std::min(out_, L.units);
      L.gram_t = Mat::Zero(k, k);
      L.gram = Eigen::MatrixXd::Zero(k, k);
      L.work_a = Eigen::MatrixXd::Zero(k, k);
      L.work_b = Eigen::MatrixXd::Zero(k, k);
      L.column_sq = Vec::Zero(L.units);
      L.all_columns.resize(static_cast<std::size_t>(L.inputs));
      for (Index c = 0; c < L.inputs; ++c) L.all_columns[static_cast<std::size_t>(c)] = c;
      L.active_columns.assign(static_cast<std::size_t>(L.inputs), 0);
    }
    Wn_.resize(out_, m * out_ + bias_);
    fill_uniform_fan_in(Wn_, m * out_, rng);

    for (auto& buffers : x_) {
      buffers.resize(static_cast<std::size_t>(m + 1));
      buffers[0] = Vec::Zero(input_dim_ + bias_);
      for (Index l = 0; l < m; ++l) buffers[static_cast<std::size_t>(l + 1)] = Vec::Zero(layers_[l].units + bias_);
      for (auto& x : buffers)
        if (bias_) x[x.size() - 1] = T(1);
    }
    phi_ = Vec::Zero(m * out_ + bias_);
    if (bias_) phi_[phi_.size() - 1] = T(1);
    collab_z_ = Vec::Zero(out_);
    collab_y_ = Vec::Zero(out_);
    collab_step_ = Vec::Zero(out_);
    target_ = Vec::Zero(target_dim_);
    regressor_ = Vec::Zero(regressor_dim_);
    prediction_ = Vec::Zero(target_dim_);
    error_ = Vec::Zero(target_dim_);
    errors_ = Mat::Zero(out_, m + 1);
    gains_.assign(static_cast<std::size_t>(m + 1), 0.0);
  }

  StepStatus step(const TrainingSample& sample, const PhaseGains& g, Eigen::Ref<Eigen::VectorXd> diag) override {
    const Index m = static_cast<Index>(layers_.size());
    cur_ ^= 1;
    std::vector<Vec>& x = x_[cur_];
    const std::vector<Vec>& x_pending = x_[cur_ ^ 1];
    x[0].head(input_dim_) = sample.input.template cast<T>();

    // Forward from step-k weights; the deferred update of step k-1 lands in the same pass.
    bool finite = true;
    for (Index l = 0; l < m; ++l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      forward_layer(L, x_pending[static_cast<std::size_t>(l)], x[static_cast<std::size_t>(l)]);
      activate_layer(L, x[static_cast<std::size_t>(l + 1)], l);
      finite = finite && L.z.allFinite();
    }
    forward_collab();

    // Errors e_o and the head-output errors E_o of the laws (vec(e_o r^T) for Jacobian heads).
    target_ = sample.target.template cast<T>();
    double regressor_sq = 1.0;
    if (regressor_dim_ > 0) {
      regressor_ = sample.regressor.template cast<T>();
      regressor_sq = static_cast<double>(regressor_.squaredNorm());
    }
    for (Index o = 0; o <= m; ++o) {
      const bool control = (o == m - 1) && sample.control_error != nullptr;
      if (control) {
        error_ = sample.control_error->template cast<T>();
      } else if (regressor_dim_ > 0) {
        const T* head = o < m ? phi_.data() + o * out_ : collab_y_.data();
        prediction_.noalias() = Eigen::Map<const Mat>(head, target_dim_, regressor_dim_) * regressor_;
        error_ = target_ - prediction_;
      } else {
        error_ = target_ - (o < m ? phi_.segment(o * out_, out_) : collab_y_.segment(0, out_));
      }
      diag[o * kDiagnosticsPerOutput + 4] = static_cast<double>(error_.squaredNorm());
      if (regressor_dim_ > 0)
        Eigen::Map<Mat>(errors_.col(o).data(), target_dim_, regressor_dim_).noalias() =
            error_ * regressor_.transpose();
      else
        errors_.col(o) = error_;
    }

    // Gains (SPEC.md section 3): alpha d(k) per sub-system, then the collaborative layer.
    for (Index l = 0; l < m; ++l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      const double alpha_d = sub_alpha_d(L, x[static_cast<std::size_t>(l)], x[static_cast<std::size_t>(l + 1)], g) *
                             regressor_sq;
      record(diag, l, decide_gain(g.l0, g.kappa, f_head_, alpha_d, g.norm != GainNorm::Off, alpha_d));
    }
    const double collab_alpha_d = g.alpha_n * static_cast<double>(phi_.squaredNorm()) * regressor_sq;
    record(diag, m, decide_gain(g.l0, g.kappa, f_collab_, collab_alpha_d, g.norm != GainNorm::Off, collab_alpha_d));

    // Laws (14)-(16), all from step-k values: delta_j uses V_j before its own update.
    for (Index l = 0; l < m; ++l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      L.gained_error = static_cast<T>(gains_[static_cast<std::size_t>(l)]) * errors_.col(l);
      finite = finite && L.gained_error.allFinite();
      if (g.alpha > 0.0) {
        L.back.noalias() = L.V.leftCols(L.units).transpose() * L.gained_error;
        L.pending_delta.head(L.units) = static_cast<T>(g.alpha) * L.ds.cwiseProduct(L.back);
        finite = finite && L.pending_delta.allFinite();
      }
    }
    finite = finite && errors_.allFinite() && collab_z_.allFinite();
    if (!finite) return StepStatus::NonFinite;

    for (Index l = 0; l < m; ++l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      if (g.alpha > 0.0) {
        L.pending = true;                                   // law (14), applied in the next pass
        if (!fuse_) flush_layer(L, x[static_cast<std::size_t>(l)]);
      }
      if (g.alpha_v > 0.0) {                                // law (15)
        L.head_step = static_cast<T>(g.alpha_v) * L.gained_error;
        L.V.noalias() += L.head_step * x[static_cast<std::size_t>(l + 1)].transpose();
      }
    }
    if (g.alpha_n > 0.0) {                                  // law (16)
      collab_step_ = static_cast<T>(g.alpha_n * gains_[static_cast<std::size_t>(m)]) * errors_.col(m);
      Wn_.noalias() += collab_step_ * phi_.transpose();
    }
    return StepStatus::Ok;
  }

  void predict(const Eigen::Ref<const Eigen::VectorXd>& input, Eigen::Ref<Eigen::MatrixXd> outputs) override {
    flush();
    const Index m = static_cast<Index>(layers_.size());
    std::vector<Vec>& x = x_[cur_];  // free: nothing is pending after flush()
    x[0].head(input_dim_) = input.template cast<T>();
    for (Index l = 0; l < m; ++l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      forward_layer(L, x[static_cast<std::size_t>(l)], x[static_cast<std::size_t>(l)]);
      activate_layer(L, x[static_cast<std::size_t>(l + 1)], l);
      outputs.col(l) = phi_.segment(l * out_, out_).template cast<double>();
    }
    forward_collab();
    outputs.col(m) = collab_y_.template cast<double>();
  }

  void flush() override {
    for (std::size_t l = 0; l < layers_.size(); ++l)
      if (layers_[l].pending) flush_layer(layers_[l], x_[cur_][l]);
  }

  Eigen::MatrixXd weights(const std::string& name) override {
    flush();
    if (name == "Wn") return Wn_.template cast<double>();
    if (name.size() >= 2 && (name[0] == 'W' || name[0] == 'V')) {
      std::size_t j = 0;
      try {
        j = std::stoul(name.substr(1));
      } catch (const std::exception&) {
        j = 0;
      }
      if (j >= 1 && j <= layers_.size()) {
        const Layer& L = layers_[j - 1];
        if (name[0] == 'W') return L.W.topRows(L.units).template cast<double>();
        return L.V.template cast<double>();
      }
    }
    throw Error("collaborative learner: no weight matrix '" + name + "' (W1..W" + std::to_string(layers_.size()) +
                ", V1..V" + std::to_string(layers_.size()) + ", Wn)");
  }

  void save(std::ostream& out) override {
    flush();
    out.precision(std::numeric_limits<T>::max_digits10);
    out << "# colearn collaborative learner weights\n"
        << "precision " << (sizeof(T) == 4 ? "float" : "double") << "\n"
        << "bias " << (bias_ ? "true" : "false") << "\n"
        << "input_dim " << input_dim_ << "\ntarget_dim " << target_dim_ << "\nregressor_dim " << regressor_dim_
        << "\nhidden";
    for (const Layer& L : layers_) out << ' ' << L.units;
    out << "\n";
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      const Layer& L = layers_[l];
      write_matrix(out, "W" + std::to_string(l + 1), L.W.topRows(L.units));
      write_matrix(out, "V" + std::to_string(l + 1), L.V);
    }
    write_matrix(out, "Wn", Wn_);
  }

 private:
  template <class M>
  static void fill_uniform_fan_in(M& matrix, Index fan_in, std::mt19937_64& rng) {
    const double limit = 1.0 / std::sqrt(static_cast<double>(fan_in));
    for (Index c = 0; c < matrix.cols(); ++c)
      for (Index i = 0; i < matrix.rows(); ++i) matrix(i, c) = static_cast<T>(uniform_symmetric(rng, limit));
  }

  template <class M>
  static void write_matrix(std::ostream& out, const std::string& name, const M& matrix) {
    out << "matrix " << name << ' ' << matrix.rows() << ' ' << matrix.cols() << "\n";
    for (Index i = 0; i < matrix.rows(); ++i) {
      for (Index c = 0; c < matrix.cols(); ++c) out << (c ? " " : "") << matrix(i, c);
      out << "\n";
    }
  }

  /// z = W_j x_j, first adding the pending update delta x_pending^T (one pass over W_j).
  void forward_layer(Layer& L, const Vec& x_pending, const Vec& x) {
    L.z.setZero();
    const Index* cols = L.all_columns.data();
    Index n = L.inputs;
    if (skip_zero_) {  // the columns where something happens
      Index* list = L.active_columns.data();
      n = 0;
      for (Index c = 0; c < L.inputs; ++c)
        if (x[c] != T(0) || (L.pending && x_pending[c] != T(0))) list[n++] = c;
      cols = list;
    }
    if (L.pending)
      columns_pass<T, true, true>(L.W.data(), L.ld, cols, n, L.pending_delta.data(), x_pending.data(), L.z.data(),
                                  x.data());
    else
      columns_pass<T, false, true>(L.W.data(), L.ld, cols, n, nullptr, nullptr, L.z.data(), x.data());
    L.pending = false;
  }

  void flush_layer(Layer& L, const Vec& x_pending) {
    const Index* cols = L.all_columns.data();
    Index n = L.inputs;
    if (skip_zero_) {
      Index* list = L.active_columns.data();
      n = 0;
      for (Index c = 0; c < L.inputs; ++c)
        if (x_pending[c] != T(0)) list[n++] = c;
      cols = list;
    }
    columns_pass<T, true, false>(L.W.data(), L.ld, cols, n, L.pending_delta.data(), x_pending.data(), nullptr,
                                 nullptr);
    L.pending = false;
  }

  /// s_j = sigma_j(z), S_j's diagonal, and head j: y_hat_j = phi_o(V_j [s_j; 1]).
  void activate_layer(Layer& L, Vec& x_next, Index l) {
    auto s = x_next.head(L.units);
    L.sigma->value(L.z.head(L.units), s);
    L.sigma->derivative(L.z.head(L.units), s, L.ds);
    L.head_z.noalias() = L.V * x_next;
    phi_o_->value(L.head_z, phi_.segment(l * out_, out_));
  }

  void forward_collab() {
    collab_z_.noalias() = Wn_ * phi_;
    phi_c_->value(collab_z_, collab_y_);
  }

  /// alpha d_j(k) = alpha_v ||s_j||^2 + (alpha^2 / alpha_v) ||x_j||^2 ||V_j S_j||^2: the paper's
  /// alpha_j d_j when alpha = alpha_v (fine-tuning) or alpha = 0 (pretraining, d_j = ||s_j||^2).
  double sub_alpha_d(Layer& L, const Vec& x_in, const Vec& x_next, const PhaseGains& g) {
    double alpha_d = g.alpha_v * static_cast<double>(x_next.squaredNorm());
    if (g.alpha > 0.0 && g.alpha_v > 0.0) {
      const double vs_sq = g.norm == GainNorm::Frobenius ? frobenius_sq(L) : spectral_sq(L, g.power_iterations);
      alpha_d += g.alpha * g.alpha / g.alpha_v * static_cast<double>(x_in.squaredNorm()) * vs_sq;
    }
    return alpha_d;
  }

  double frobenius_sq(Layer& L) {
    L.column_sq.noalias() = L.V.leftCols(L.units).colwise().squaredNorm().transpose();
    return static_cast<double>(L.ds.cwiseAbs2().dot(L.column_sq));
  }

  /// Upper bound on ||V_j S_j||_2^2 (gain_rule.hpp); the factor covers the rounding of the
  /// Gram matrix in T (relative error below units * epsilon).
  double spectral_sq(Layer& L, int squarings) {
    L.vs.noalias() = L.V.leftCols(L.units) * L.ds.asDiagonal();
    // Symmetric Gram matrix of the smaller side, by contiguous dot products.
    const Index k = L.gram_t.rows();
    for (Index i = 0; i < k; ++i)
      for (Index j = 0; j <= i; ++j) {
        const T g = out_ <= L.units ? L.vs.row(i).dot(L.vs.row(j)) : L.vs.col(i).dot(L.vs.col(j));
        L.gram_t(i, j) = g;
        L.gram_t(j, i) = g;
      }
    L.gram = L.gram_t.template cast<double>();
    const double rounding = 1.0 + 2.0 * static_cast<double>(L.units) * std::numeric_limits<T>::epsilon();
    return rounding * spectral_norm_sq_upper_bound(L.gram, squarings, L.work_a, L.work_b);
  }

  void record(Eigen::Ref<Eigen::VectorXd>& diag, Index o, const GainDecision& d) {
    gains_[static_cast<std::size_t>(o)] = d.gain;
    const Index base = o * kDiagnosticsPerOutput;
    diag[base + 0] = d.gain;
    diag[base + 1] = d.bound;
    diag[base + 2] = d.bound_active ? 1.0 : 0.0;
    diag[base + 3] = d.margin;
  }

  const bool skip_zero_, fuse_;
  const Index bias_, input_dim_, target_dim_, regressor_dim_, out_;
  const Activation* phi_o_;
  const Activation* phi_c_;
  const double f_head_, f_collab_;
  std::vector<Layer> layers_;
  RowMat Wn_;  // P x (m P + b)
  // Layer inputs x_1..x_{m+1} ([s_j; 1]), twice: the deferred update needs step k's.
  std::array<std::vector<Vec>, 2> x_;
  int cur_ = 0;
  Vec phi_;  // [y_hat_1; ...; y_hat_m; 1]
  Vec collab_z_, collab_y_;
  Vec collab_step_;  // P: alpha_n L_n E_n
  Vec target_, regressor_, prediction_, error_;
  Mat errors_;                // P x (m+1): E_o per output
  std::vector<double> gains_;  // l(k) per output
};

}  // namespace

// --- parameters ------------------------------------------------------------------------

ParamSpecs collaborative_param_specs() {
  ParamSpecs s;
  s.push_back(ParamSpec::int_list("hidden", {150, 100, 50},
                                  "units of the hidden layers W_1..W_m; one head (sub-system) at every depth")
                  .min(1)
                  .required_non_empty());
  s.push_back(ParamSpec::activation_list("hidden_activation", "sigmoid",
                                         "sigma_j of the hidden layers: one for all or one per layer"));
  s.push_back(ParamSpec::activation("output_activation", "sigmoid",
                                    "phi_o of every head; its slope bound is f_phiM in the gain rule"));
  s.push_back(ParamSpec::activation("collab_activation", "sigmoid", "phi_c of the collaborative layer"));
  s.push_back(ParamSpec::boolean("bias", true, "append a constant 1 to every layer's input"));
  s.push_back(ParamSpec::string("init", "glorot_sigmoid",
                                "W_j init: glorot_sigmoid U(+-4 sqrt(6/(in+out))), glorot U(+-sqrt(6/(in+out))), "
                                "uniform_fan_in U(-1,1)/sqrt(in)")
                  .one_of({"glorot_sigmoid", "glorot", "uniform_fan_in"}));
  s.push_back(ParamSpec::real_list("init_scale", {},
                                   "per hidden layer factor on the W_j init limit (empty: 1; one value: all)")
                  .min(0.0, true));
  s.push_back(ParamSpec::string("precision", "float", "arithmetic of weights and buffers").one_of({"float", "double"}));
  s.push_back(ParamSpec::boolean("skip_zero_inputs", false,
                                 "skip W_j columns whose input is exactly 0 (exact; MNIST: ~80% of pixels)"));
  s.push_back(ParamSpec::boolean("fuse_updates", true,
                                 "defer W_j's rank-1 update into the next forward pass (same numbers, one pass)"));
  for (int p = 0; p < 3; ++p) {
    const std::string prefix = std::string(kPhaseNames[p]) + ".";
    const double alpha_default = p == 0 ? 0.0 : 1.0;  // pretraining freezes W_j
    s.push_back(ParamSpec::real(prefix + "l0", 0.01, "gain each step starts from (paper: 0.01 MNIST, 0.05 robot)")
                    .min(0.0, true));
    s.push_back(ParamSpec::real(prefix + "kappa", 0.5, "safety factor on the convergence bound of the gain")
                    .min(0.0, true)
                    .max(1.0, true));
    s.push_back(ParamSpec::string(prefix + "norm", "spectral",
                                  "norm of V_j S_j in d_j: spectral (tight), frobenius (looser), off (l = l0)")
                    .one_of({"spectral", "frobenius", "off"}));
    s.push_back(ParamSpec::real(prefix + "alpha", alpha_default, "alpha_j of law (14); 0 freezes W_j").min(0.0));
    s.push_back(ParamSpec::real(prefix + "alpha_v", 1.0, "alpha_j^> of law (15), the heads V_j").min(0.0));
    s.push_back(ParamSpec::real(prefix + "alpha_n", 1.0, "alpha_n of law (16), the collaborative layer").min(0.0));
    s.push_back(ParamSpec::integer(prefix + "power_iterations", 4,
                                   "squarings t of the spectral bound tr(G^(2^t))^(1/2^t) >= ||V_j S_j||_2^2")
                    .min(0)
                    .max(30));
  }
  return s;
}

CollaborativeSpec spec_from_params(const Params& params) {
  CollaborativeSpec spec;
  for (std::int64_t h : params.get_int_list("hidden")) {
    if (h < 1) throw ConfigError("hidden", "positive layer sizes");
    spec.hidden.push_back(static_cast<Index>(h));
  }
  const std::size_t m = spec.hidden.size();
  if (m == 0) throw ConfigError("hidden", "at least one hidden layer");
  const auto& acts = params.get_activation_list("hidden_activation");
  if (acts.size() != 1 && acts.size() != m)
    throw ConfigError("hidden_activation", "one activation for all layers or one per hidden layer (" +
                                               std::to_string(m) + "), got " + std::to_string(acts.size()));
  for (std::size_t l = 0; l < m; ++l) spec.hidden_activations.push_back(acts.size() == 1 ? acts[0] : acts[l]);
  for (const auto& a : spec.hidden_activations)
    if (!a) throw ConfigError("hidden_activation", "an activation plugin");
  spec.output_activation = params.get_activation("output_activation");
  spec.collab_activation = params.get_activation("collab_activation");
  if (!spec.output_activation) throw ConfigError("output_activation", "an activation plugin");
  if (!spec.collab_activation) throw ConfigError("collab_activation", "an activation plugin");
  for (const char* name : {"output_activation", "collab_activation"}) {
    const double f = params.get_activation(name)->slope_bound();
    if (!(f > 0.0) || !std::isfinite(f))
      throw ConfigError(name, "an activation with a finite positive slope bound (f_phiM), got " + std::to_string(f));
  }
  spec.bias = params.get_bool("bias");
  const std::string& init = params.get_string("init");
  spec.init = init == "glorot" ? InitScheme::Glorot
              : init == "uniform_fan_in" ? InitScheme::UniformFanIn
                                         : InitScheme::GlorotSigmoid;
  const auto& scale = params.get_real_list("init_scale");
  if (!scale.empty() && scale.size() != 1 && scale.size() != m)
    throw ConfigError("init_scale", "no value, one value, or one per hidden layer (" + std::to_string(m) + "), got " +
                                        std::to_string(scale.size()));
  for (std::size_t l = 0; l < m; ++l) spec.init_scale.push_back(scale.empty() ? 1.0 : scale[scale.size() == 1 ? 0 : l]);
  spec.use_double = params.get_string("precision") == "double";
  spec.skip_zero_inputs = params.get_bool("skip_zero_inputs");
  spec.fuse_updates = params.get_bool("fuse_updates");
  for (int p = 0; p < 3; ++p) {
    const std::string prefix = std::string(kPhaseNames[p]) + ".";
    PhaseGains& g = spec.phases[static_cast<std::size_t>(p)];
    g.l0 = params.get_real(prefix + "l0");
    g.kappa = params.get_real(prefix + "kappa");
    const std::string& norm = params.get_string(prefix + "norm");
    g.norm = norm == "frobenius" ? GainNorm::Frobenius : norm == "off" ? GainNorm::Off : GainNorm::Spectral;
    g.alpha = params.get_real(prefix + "alpha");
    g.alpha_v = params.get_real(prefix + "alpha_v");
    g.alpha_n = params.get_real(prefix + "alpha_n");
    g.power_iterations = static_cast<int>(params.get_int(prefix + "power_iterations"));
    if (g.alpha > 0.0 && g.alpha_v == 0.0)
      throw ConfigError(prefix + "alpha", "0 when " + prefix +
                                              "alpha_v is 0: the convergence argument (eq. 31) pairs the W_j "
                                              "update with the head update");
  }
  return spec;
}

// --- the learner -------------------------------------------------------------------------

CollaborativeLearner::CollaborativeLearner(const Params& params, const HostContext& /*context*/)
    : CollaborativeLearner(spec_from_params(params)) {}

CollaborativeLearner::CollaborativeLearner(CollaborativeSpec spec) : spec_(std::move(spec)) {}

CollaborativeLearner::~CollaborativeLearner() = default;

void CollaborativeLearner::setup(const ProblemShape& shape, std::uint64_t seed) {
  if (shape.input_dim < 1 || shape.target_dim < 1 || shape.regressor_dim < 0)
    throw Error("collaborative learner: cannot set up for input_dim " + std::to_string(shape.input_dim) +
                ", target_dim " + std::to_string(shape.target_dim) + ", regressor_dim " +
                std::to_string(shape.regressor_dim) + ": expected input_dim >= 1, target_dim >= 1, regressor_dim >= 0");
  shape_ = shape;
  diagnostics_.clear();
  const std::vector<std::string> names = output_names();
  for (const std::string& o : names) {
    diagnostics_.push_back({"gain_" + o, Aggregate::Mean, "gain l(k) used by " + o + " (L = l I)", false});
    diagnostics_.push_back(
        {"gain_bound_" + o, Aggregate::Mean, "kappa 2/(f_phiM alpha d(k)) of " + o + " (inf when alpha d = 0)", false});
    diagnostics_.push_back(
        {"bound_active_" + o, Aggregate::Mean, "share of steps where the bound cut " + o + "'s gain below l0", false});
    diagnostics_.push_back({"margin_" + o, Aggregate::Min,
                            "1 - f_phiM alpha d(k) l(k) / 2 of " + o + ": > 0 certifies Delta V <= 0 (eqs. 39-40)",
                            true});
    diagnostics_.push_back({"sq_error_" + o, Aggregate::Mean, "||e(k)||^2 of " + o, false});
  }
  if (spec_.use_double)
    engine_ = std::make_unique<EngineT<double>>(spec_, shape, seed);
  else
    engine_ = std::make_unique<EngineT<float>>(spec_, shape, seed);
}

std::vector<std::string> CollaborativeLearner::output_names() const {
  std::vector<std::string> names;
  for (std::size_t j = 1; j <= spec_.hidden.size(); ++j) names.push_back("sub" + std::to_string(j));
  names.push_back("collab");
  return names;
}

std::size_t CollaborativeLearner::control_output() const { return spec_.hidden.size() - 1; }

std::vector<std::string> CollaborativeLearner::phases() const { return {"pretrain", "finetune", "online"}; }

void CollaborativeLearner::begin_phase(const std::string& phase) {
  for (int p = 0; p < 3; ++p)
    if (phase == kPhaseNames[p]) {
      if (engine_) engine_->flush();
      phase_ = static_cast<PhaseId>(p);
      return;
    }
  throw Error("collaborative learner: unknown phase '" + phase + "'; expected pretrain, finetune or online");
}

void CollaborativeLearner::end_epoch() {
  if (engine_) engine_->flush();
}

const std::vector<DiagnosticSpec>& CollaborativeLearner::diagnostics() const { return diagnostics_; }

StepStatus CollaborativeLearner::step(const TrainingSample& sample, Eigen::Ref<Eigen::VectorXd> diagnostics_out) {
  if (!engine_) throw Error("collaborative learner: step() before setup()");
  if (sample.input.size() != shape_.input_dim) throw Error(size_message("input", shape_.input_dim, sample.input.size()));
  if (sample.target.size() != shape_.target_dim)
    throw Error(size_message("target", shape_.target_dim, sample.target.size()));
  if (sample.regressor.size() != shape_.regressor_dim)
    throw Error(size_message("regressor", shape_.regressor_dim, sample.regressor.size()));
  if (sample.control_error && sample.control_error->size() != shape_.target_dim)
    throw Error(size_message("control_error", shape_.target_dim, sample.control_error->size()));
  const Index want = static_cast<Index>(diagnostics_.size());
  if (diagnostics_out.size() != want) throw Error(size_message("diagnostics_out", want, diagnostics_out.size()));
  return engine_->step(sample, spec_.phases[static_cast<std::size_t>(phase_)], diagnostics_out);
}

void CollaborativeLearner::predict(const Eigen::Ref<const Eigen::VectorXd>& input, Eigen::Ref<Eigen::MatrixXd> outputs) {
  if (!engine_) throw Error("collaborative learner: predict() before setup()");
  if (input.size() != shape_.input_dim) throw Error(size_message("input", shape_.input_dim, input.size()));
  if (outputs.rows() != shape_.output_dim() || outputs.cols() != static_cast<Index>(spec_.hidden.size() + 1))
    throw Error("collaborative learner: wrong outputs size: expected " + std::to_string(shape_.output_dim()) + " x " +
                std::to_string(spec_.hidden.size() + 1) + ", got " + std::to_string(outputs.rows()) + " x " +
                std::to_string(outputs.cols()));
  engine_->predict(input, outputs);
}

void CollaborativeLearner::save(std::ostream& out) const {
  if (!engine_) throw Error("collaborative learner: save() before setup()");
  engine_->save(out);  // flushes deferred updates: logically const
}

Eigen::MatrixXd CollaborativeLearner::weights(const std::string& name) const {
  if (!engine_) throw Error("collaborative learner: weights() before setup()");
  return engine_->weights(name);
}

}  // namespace colearn::collaborative
