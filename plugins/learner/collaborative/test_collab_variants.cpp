// Tests of the collaborative layer's variants (collab_input, <phase>.collab_gain_scale):
// the layer sees the vector its variant names, learns from it under the same certificate,
// its own gain scales only its gain, and a saved state of one variant is refused by another.
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "colearn/checkpoint.hpp"
#include "colearn/random.hpp"
#include "collaborative_learner.hpp"
#include "test_plugins.hpp"

using namespace colearn;
using namespace colearn::collaborative;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

std::unique_ptr<CollaborativeLearner> make_variant(const std::string& input, std::map<std::string, ParamValue> given = {}) {
  const ActivationPtr sigmoid = test::make_shared_plugin<Activation>("sigmoid");
  given["hidden"] = std::vector<std::int64_t>{9, 6};
  given["hidden_activation"] = std::vector<ActivationPtr>{sigmoid};
  given["output_activation"] = sigmoid;
  given["collab_activation"] = sigmoid;
  given["collab_input"] = input;
  if (!given.count("precision")) given["precision"] = std::string("double");
  return std::make_unique<CollaborativeLearner>(make_params(collaborative_param_specs(), given), test::test_context());
}

VectorXd logistic(const VectorXd& z) { return (1.0 + (-z.array()).exp()).inverse().matrix(); }
VectorXd with_one(const VectorXd& v) {
  VectorXd a(v.size() + 1);
  a << v, 1.0;
  return a;
}

/// The vector c the variant's collaborative layer should see at `input`, from the weights.
VectorXd expected_collab_input(const CollaborativeLearner& l, const std::string& variant, const VectorXd& input) {
  VectorXd x = with_one(input), heads(0), logits(0);
  for (int j = 1; j <= 2; ++j) {
    const VectorXd s = logistic(l.weights("W" + std::to_string(j)) * x);
    x = with_one(s);
    const VectorXd z = l.weights("V" + std::to_string(j)) * x;
    heads.conservativeResize(heads.size() + z.size());
    heads.tail(z.size()) = logistic(z);
    logits.conservativeResize(logits.size() + z.size());
    logits.tail(z.size()) = z;
  }
  if (variant == "heads") return with_one(heads);
  if (variant == "head_logits") return with_one(logits);
  if (variant == "centred_heads") return with_one((2.0 * heads.array() - 1.0).matrix());
  VectorXd both(heads.size() + x.size() - 1);  // heads_and_hidden: x is [s_2; 1]
  both << heads, x.head(x.size() - 1);
  return with_one(both);
}

struct SmallProblem {
  std::vector<VectorXd> x, y;
};
SmallProblem small_problem(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  SmallProblem p;
  for (int i = 0; i < n; ++i) {
    VectorXd x(7), y(3);
    for (Index k = 0; k < 7; ++k) x[k] = 2.0 * uniform01(rng) - 1.0;
    // A smooth target the heads can learn, in (0, 1).
    y << 0.5 + 0.4 * std::tanh(x[0] + x[1]), 0.5 + 0.4 * std::sin(x[2]), 0.5 - 0.3 * x[3] * x[4];
    p.x.push_back(x);
    p.y.push_back(y);
  }
  return p;
}

const ProblemShape kShape{7, 3, 0, 0};

}  // namespace

TEST_CASE("collab_input: the collaborative layer sees the vector its variant names", "[learner][collaborative][variants]") {
  const std::string variant = GENERATE(as<std::string>{}, "heads", "head_logits", "centred_heads", "heads_and_hidden");
  INFO("collab_input " << variant);
  auto learner = make_variant(variant);
  learner->setup(kShape, 3);
  const Index expected_columns = variant == "heads_and_hidden" ? 2 * 3 + 6 + 1 : 2 * 3 + 1;
  REQUIRE(learner->weights("Wn").cols() == expected_columns);
  const SmallProblem p = small_problem(30, 8);
  VectorXd diag(learner->diagnostics().size());
  learner->begin_phase("finetune");
  for (std::size_t k = 0; k < 20; ++k) REQUIRE(learner->step(TrainingSample(p.x[k], p.y[k], VectorXd()), diag) == StepStatus::Ok);
  MatrixXd out(3, 3);
  for (std::size_t k = 20; k < 30; ++k) {
    learner->predict(p.x[k], out);
    const VectorXd c = expected_collab_input(*learner, variant, p.x[k]);
    const VectorXd collab = logistic(learner->weights("Wn") * c);
    CHECK((out.col(2) - collab).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("collab_input: every variant learns under the convergence certificate", "[learner][collaborative][variants]") {
  const std::string variant = GENERATE(as<std::string>{}, "head_logits", "centred_heads", "heads_and_hidden");
  const double scale = GENERATE(1.0, 4.0);
  INFO("collab_input " << variant << ", collab_gain_scale " << scale);
  auto learner = make_variant(variant, {{"finetune.l0", 0.5}, {"finetune.collab_gain_scale", scale}});
  learner->setup(kShape, 1);
  const SmallProblem p = small_problem(200, 2);
  VectorXd diag(learner->diagnostics().size());
  learner->begin_phase("finetune");
  auto epoch = [&] {
    double collab_sq = 0.0;
    for (std::size_t k = 0; k < p.x.size(); ++k) {
      REQUIRE(learner->step(TrainingSample(p.x[k], p.y[k], VectorXd()), diag) == StepStatus::Ok);
      REQUIRE(diag[2 * 5 + 3] > 0.0);  // the collaborative layer's margin: certified at every step
      collab_sq += diag[2 * 5 + 4];
    }
    return collab_sq / static_cast<double>(p.x.size());
  };
  const double first = epoch();
  double last = first;
  for (int e = 0; e < 20; ++e) last = epoch();
  INFO("collaborative squared error: first epoch " << first << ", last " << last);
  CHECK(last < 0.5 * first);
}

TEST_CASE("collab_gain_scale multiplies the collaborative layer's l0 only", "[learner][collaborative][variants]") {
  const std::string variant = GENERATE(as<std::string>{}, "heads", "head_logits");
  auto learner = make_variant(variant, {{"pretrain.l0", 1e-4}, {"pretrain.collab_gain_scale", 3.0}});
  learner->setup(kShape, 5);
  const SmallProblem p = small_problem(5, 4);
  VectorXd diag(learner->diagnostics().size());
  learner->begin_phase("pretrain");
  for (std::size_t k = 0; k < p.x.size(); ++k) {
    REQUIRE(learner->step(TrainingSample(p.x[k], p.y[k], VectorXd()), diag) == StepStatus::Ok);
    CHECK(diag[0 * 5 + 0] == 1e-4);  // the heads keep l0 (their bounds are far above it)
    CHECK(diag[1 * 5 + 0] == 1e-4);
    CHECK(diag[2 * 5 + 0] == 1e-4 * 3.0);
  }
}

TEST_CASE("collab_input: a state of one variant is refused by another, naming both", "[learner][collaborative][variants]") {
  auto source = make_variant("head_logits");
  source->setup(kShape, 3);
  CheckpointWriter out("learner collaborative");
  source->save_state(out);
  const CheckpointReader in(out.bytes(), "run/model.ckpt");
  auto same_shape = make_variant("centred_heads");
  same_shape->setup(kShape, 3);
  CHECK_THROWS_WITH(same_shape->load_state(in, StateScope::Weights),
                    Catch::Contains("run/model.ckpt: written with collab_input: head_logits, this collaborative "
                                    "learner has collab_input: centred_heads"));
  auto again = make_variant("head_logits");
  again->setup(kShape, 9);
  again->load_state(in, StateScope::Everything);
  CHECK(again->weights("Wn") == source->weights("Wn"));
  // The paper's layer writes no collab_input record: its states read as before.
  auto paper = make_variant("heads");
  paper->setup(kShape, 3);
  CheckpointWriter paper_out("learner collaborative");
  paper->save_state(paper_out);
  CHECK_FALSE(CheckpointReader(paper_out.bytes(), "p.ckpt").has("collab_input"));
}
