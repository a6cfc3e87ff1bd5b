// Fuzz target: checkpoints (colearn/checkpoint.hpp, framework/src/sdk/checkpoint.cpp) and
// the learners that load them. The input's first byte says how the rest is used:
//   bit 0  set: the last 4 bytes are replaced by the CRC-32 of the others, so mutations
//          get past the checksum and reach the record parser and the learners;
//   bit 1  the learner: sgd (0) or collaborative (1), built through the host's loader and
//          set up for input 3, target 2 (the shape the seeds were written for);
//   bit 2  the scope: Everything (resume) or Weights (init_from).
// The reader parses and verifies the bytes; every record is then read back with every
// getter, and the checkpoint is loaded into a freshly set-up learner, which must then
// step and predict on a fixed sample. Expected: a colearn::Error, or a learner whose
// state is whole (no crash, no sanitizer report, nothing out of bounds).
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <zlib.h>

#include "colearn/checkpoint.hpp"
#include "colearn/error.hpp"
#include "colearn/learner.hpp"
#include "test_plugins.hpp"

namespace {

colearn::ProblemShape fuzz_shape() {
  colearn::ProblemShape shape;
  shape.input_dim = 3;
  shape.target_dim = 2;
  return shape;
}

void read_every_record(const colearn::CheckpointReader& in) {
  for (const std::string& name : in.names()) {
    const auto [rows, cols] = in.shape(name);
    try {
      in.get_string(name);
    } catch (const colearn::Error&) {
    }
    try {
      in.get_ints(name);
    } catch (const colearn::Error&) {
    }
    try {
      in.get_real(name);
    } catch (const colearn::Error&) {
    }
    try {
      std::mt19937_64 engine;
      in.get_random_engine(name, engine);
    } catch (const colearn::Error&) {
    }
    if (rows <= 64 && cols <= 64) {  // the shape a caller would have allocated for it
      try {
        Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
        in.get_matrix(name, m);
      } catch (const colearn::Error&) {
      }
      try {
        Eigen::MatrixXf m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
        in.get_matrix(name, m);
      } catch (const colearn::Error&) {
      }
    }
  }
}

void load_into_learner(const colearn::CheckpointReader& in, bool collaborative, colearn::StateScope scope) {
  auto learner = colearn::test::make_plugin<colearn::Learner>(collaborative ? "collaborative" : "sgd",
                                                              {{"hidden", std::vector<std::int64_t>{4, 3}}});
  learner->setup(fuzz_shape(), 7);
  try {
    learner->load_state(in, scope);
  } catch (const colearn::Error&) {
    return;
  }
  // What was loaded must be usable: one step and one prediction on a fixed sample.
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 0.25), y = Eigen::VectorXd::Constant(2, 0.5), r(0);
  Eigen::VectorXd diagnostics(static_cast<Eigen::Index>(learner->diagnostics().size()));
  learner->step(colearn::TrainingSample(x, y, r), diagnostics);
  Eigen::MatrixXd outputs(2, static_cast<Eigen::Index>(learner->output_names().size()));
  learner->predict(x, outputs);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  if ((mode & 1) && bytes.size() >= 4) {
    const std::size_t body = bytes.size() - 4;
    const auto crc = static_cast<std::uint32_t>(
        crc32_z(crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()), static_cast<z_size_t>(body)));
    bytes.replace(body, 4, reinterpret_cast<const char*>(&crc), 4);
  }
  try {
    const colearn::CheckpointReader in(std::move(bytes), "fuzz.ckpt");
    read_every_record(in);
    load_into_learner(in, mode & 2, (mode & 4) ? colearn::StateScope::Weights : colearn::StateScope::Everything);
  } catch (const colearn::Error&) {
  }
  return 0;
}
