// simd (the W_j passes compiled for the build's instruction set and for AVX-512, chosen at
// run time) and spectral_bound: as_needed (the Frobenius screen before the spectral bound).
// Both are speed options that must not change a learned number: the tests compare bit for
// bit against the default path, and check that what as_needed reports is still a certificate.
#include <random>
#include <tuple>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "colearn/random.hpp"
#include "collaborative_learner.hpp"
#include "column_kernel_table.hpp"
#include "test_plugins.hpp"

using namespace colearn;
using namespace colearn::collaborative;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

std::unique_ptr<CollaborativeLearner> make_learner(std::map<std::string, ParamValue> given) {
  const ActivationPtr sigmoid = test::make_shared_plugin<Activation>("sigmoid");
  given["hidden_activation"] = std::vector<ActivationPtr>{sigmoid};
  given["output_activation"] = sigmoid;
  given["collab_activation"] = sigmoid;
  return std::make_unique<CollaborativeLearner>(make_params(collaborative_param_specs(), given), test::test_context());
}

struct Data {
  std::vector<VectorXd> x, y;
};

Data screening_data(int n, Index in, Index out, std::uint64_t seed, double zero_share) {
  std::mt19937_64 rng(seed);
  Data d;
  for (int i = 0; i < n; ++i) {
    VectorXd x(in), y(out);
    for (Index k = 0; k < in; ++k) x[k] = uniform01(rng) < zero_share ? 0.0 : 2.0 * uniform01(rng) - 1.0;
    for (Index k = 0; k < out; ++k) y[k] = uniform01(rng);
    d.x.push_back(x);
    d.y.push_back(y);
  }
  return d;
}

struct Run {
  std::vector<MatrixXd> weights;
  std::vector<VectorXd> diagnostics;
  MatrixXd predictions;
};

/// A pretraining and two fine-tuning epochs, with a predict() mid-epoch.
Run train(std::map<std::string, ParamValue> given, const Data& d, Index out) {
  auto learner = make_learner(std::move(given));
  learner->setup(ProblemShape{d.x.front().size(), out, 0, static_cast<int>(out)}, 11);
  VectorXd diag(learner->diagnostics().size());
  MatrixXd o(out, learner->spec().layers() + 1);
  Run run;
  run.predictions = MatrixXd::Zero(out, 3 * o.cols());
  int e = 0;
  for (const char* phase : {"pretrain", "finetune", "finetune"}) {
    learner->begin_phase(phase);
    for (std::size_t k = 0; k < d.x.size(); ++k) {
      REQUIRE(learner->step(TrainingSample(d.x[k], d.y[k], VectorXd()), diag) == StepStatus::Ok);
      run.diagnostics.push_back(diag);
      if (k == d.x.size() / 2) {
        learner->predict(d.x[0], o);
        run.predictions.middleCols(e * o.cols(), o.cols()) = o;
      }
    }
    learner->end_epoch();
    ++e;
  }
  for (Index j = 1; j <= learner->spec().layers(); ++j) {
    run.weights.push_back(learner->weights("W" + std::to_string(j)));
    run.weights.push_back(learner->weights("V" + std::to_string(j)));
  }
  run.weights.push_back(learner->weights("Wn"));
  return run;
}

template <class T>
std::vector<T> random_buffer(std::size_t n, std::mt19937_64& rng) {
  std::vector<T> v(n);
  for (T& x : v) x = static_cast<T>(2.0 * uniform01(rng) - 1.0);
  return v;
}

/// Every pass of two kernel tables on the same random inputs, for rows of 1..12 cache
/// lines (every block split), all columns and a sparse list: the outputs bit for bit.
template <class T>
void compare_tables(const ColumnKernelTable<T>& a, const ColumnKernelTable<T>& b) {
  using I = std::ptrdiff_t;
  constexpr I kLine = static_cast<I>(64 / sizeof(T));
  std::mt19937_64 rng(5);
  const I inputs = 37, p_max = 9, stride = 16;
  for (I lines = 1; lines <= 12; ++lines) {
    const I ld = lines * kLine;
    std::vector<I> all(static_cast<std::size_t>(inputs)), some;
    for (I c = 0; c < inputs; ++c) {
      all[static_cast<std::size_t>(c)] = c;
      if (c % 3 != 1) some.push_back(c);
    }
    const std::vector<T> W0 = random_buffer<T>(static_cast<std::size_t>(ld * inputs), rng);
    const std::vector<T> delta = random_buffer<T>(static_cast<std::size_t>(ld), rng);
    const std::vector<T> deltas = random_buffer<T>(static_cast<std::size_t>(ld * p_max), rng);
    const std::vector<T> xa = random_buffer<T>(static_cast<std::size_t>(inputs), rng);
    const std::vector<T> xb = random_buffer<T>(static_cast<std::size_t>(inputs), rng);
    const std::vector<T> xs = random_buffer<T>(static_cast<std::size_t>(inputs * stride), rng);
    const std::vector<T> z0 = random_buffer<T>(static_cast<std::size_t>(ld), rng);
    for (const std::vector<I>* list : {&all, &some, static_cast<std::vector<I>*>(nullptr)}) {
      const std::vector<I>* cols = list ? list : &all;  // null: every column, without a list
      const I* index = list ? list->data() : nullptr;
      const I n = static_cast<I>(cols->size());
      INFO(lines << " cache lines, " << n << " columns" << (list ? "" : " (no list)"));
      auto same = [&](auto&& pass) {
        std::vector<T> Wa = W0, Wb = W0, za = z0, zb = z0;
        pass(a, Wa.data(), za.data());
        pass(b, Wb.data(), zb.data());
        CHECK(Wa == Wb);
        CHECK(za == zb);
      };
      same([&](const ColumnKernelTable<T>& t, T* W, T* z) {
        t.update_forward(W, ld, index, n, delta.data(), xa.data(), z, xb.data());
      });
      same([&](const ColumnKernelTable<T>& t, T* W, T* z) {
        t.update(W, ld, index, n, delta.data(), xa.data(), z, xb.data());
      });
      same([&](const ColumnKernelTable<T>& t, T* W, T* z) {
        t.forward(W, ld, index, n, nullptr, nullptr, z, xb.data());
      });
      for (I p = 1; p <= p_max; p += 4) {
        same([&](const ColumnKernelTable<T>& t, T* W, T* z) {
          t.rank_update_forward(W, ld, index, n, deltas.data(), p, xs.data(), stride, z, xb.data());
        });
        same([&](const ColumnKernelTable<T>& t, T* W, T* z) {
          t.rank_update(W, ld, index, n, deltas.data(), p, xs.data(), stride, z, xb.data());
        });
      }
    }
  }
}

}  // namespace

TEST_CASE("simd: the AVX-512 passes give the build's numbers bit for bit", "[learner][collaborative][simd]") {
  const ColumnKernelTable<float>* wide = avx512_column_kernels<float>();
  if (wide == nullptr)
    WARN("no AVX-512 passes here (not built, or this CPU lacks AVX-512): simd: auto is the build's ("
         << build_column_kernels<float>().isa << ")");
  CHECK(std::string(widest_column_kernels<float>().isa) == (wide ? "avx512" : build_column_kernels<float>().isa));
  if (wide) {
    compare_tables(build_column_kernels<float>(), *wide);
    compare_tables(build_column_kernels<double>(), *avx512_column_kernels<double>());
  }
}

TEST_CASE("simd: auto and build train to the same numbers bit for bit", "[learner][collaborative][simd]") {
  const std::string precision = GENERATE(as<std::string>{}, "float", "double");
  const std::string update = GENERATE(as<std::string>{}, "sequential", "deferred");
  const bool skip = GENERATE(false, true);
  INFO(precision << ", update " << update << ", skip_zero_inputs " << skip << "; simd: auto runs "
                 << widest_column_kernels<float>().isa);
  // 160 units: 10 cache lines of float (20 of double), the widest blocks of either table.
  const Data d = screening_data(40, 50, 4, 3, 0.6);
  auto given = [&](const std::string& simd) {
    return std::map<std::string, ParamValue>{{"hidden", std::vector<std::int64_t>{160, 37, 9}},
                                             {"precision", precision},
                                             {"update", update},
                                             {"deferred_rank", std::int64_t{3}},
                                             {"skip_zero_inputs", skip},
                                             {"simd", simd}};
  };
  const Run build = train(given("build"), d, 4), best = train(given("auto"), d, 4);
  for (std::size_t i = 0; i < build.weights.size(); ++i) CHECK(best.weights[i] == build.weights[i]);
  bool same_diagnostics = true;
  for (std::size_t i = 0; i < build.diagnostics.size(); ++i)
    same_diagnostics = same_diagnostics && best.diagnostics[i] == build.diagnostics[i];
  CHECK(same_diagnostics);
  CHECK(best.predictions == build.predictions);
}

TEST_CASE("spectral_bound as_needed: the same gains and weights, its bound and margins still certify",
          "[learner][collaborative][gain]") {
  const std::string precision = GENERATE(as<std::string>{}, "float", "double");
  const std::string kernels = GENERATE(as<std::string>{}, "reference", "fast");
  const std::string norm = GENERATE(as<std::string>{}, "spectral", "off");
  // l0 = 0.02: the Frobenius screen settles most steps; 3: the bound cuts the gain, so the
  // spectral bound decides (and with norm off the condition fails at times).
  const double l0 = GENERATE(0.02, 3.0);
  INFO(precision << ", kernels " << kernels << ", finetune.norm " << norm << ", l0 " << l0);
  const Data d = screening_data(60, 30, 10, 9, 0.3);
  auto given = [&](const std::string& bound) {
    return std::map<std::string, ParamValue>{{"hidden", std::vector<std::int64_t>{17, 12}},
                                             {"precision", precision},
                                             {"kernels", kernels},
                                             {"finetune.norm", norm},
                                             {"finetune.l0", l0},
                                             {"spectral_bound", bound}};
  };
  const Run always = train(given("always"), d, 10), as_needed = train(given("as_needed"), d, 10);
  for (std::size_t i = 0; i < always.weights.size(); ++i) CHECK(as_needed.weights[i] == always.weights[i]);
  CHECK(as_needed.predictions == always.predictions);
  // Per output: gain, bound, bound_active, margin, error (test_collaborative.cpp).
  const Index outputs = 3, per_output = 5;
  int screened = 0, decided = 0;
  bool gains_equal = true, bounds_below = true, margins_below = true, certified = true, failing_equal = true;
  for (std::size_t k = 0; k < always.diagnostics.size(); ++k) {
    const VectorXd& a = always.diagnostics[k];
    const VectorXd& n = as_needed.diagnostics[k];
    for (Index o = 0; o + 1 < outputs; ++o) {  // the sub-systems (the collaborative layer has no V_j S_j)
      const Index base = o * per_output;
      gains_equal = gains_equal && n[base] == a[base] && n[base + 2] == a[base + 2];
      bounds_below = bounds_below && n[base + 1] <= a[base + 1];
      margins_below = margins_below && n[base + 3] <= a[base + 3];
      if (n[base + 1] == a[base + 1] && n[base + 3] == a[base + 3]) ++decided;
      else ++screened;
      certified = certified && (n[base + 3] > 0.0 || n[base + 3] == a[base + 3]);
      if (a[base + 3] <= 0.0) failing_equal = failing_equal && n[base + 3] == a[base + 3];
    }
  }
  INFO(screened << " sub-system steps settled by the Frobenius screen, " << decided << " by the spectral bound");
  CHECK(gains_equal);
  CHECK(bounds_below);   // a looser norm: a lower gain bound
  CHECK(margins_below);  // and a lower margin
  CHECK(certified);      // a margin it reports is positive, or the spectral bound's own
  CHECK(failing_equal);  // where the condition fails, it is reported exactly as with always
  CHECK(screened > 0);
  if (l0 > 1.0) CHECK(decided > 0);
}
