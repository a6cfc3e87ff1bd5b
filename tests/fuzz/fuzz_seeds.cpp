// Writes the seed corpora of the IDX, robot-log and checkpoint fuzz targets (the others
// take the repository's files as they are; tests/fuzz/run_fuzzers.sh):
//   fuzz_seeds DIR   ->  DIR/idx/*, DIR/robot_log/*, DIR/checkpoint/*
// IDX seeds are the test suite's synthetic MNIST-format files (tests/support/
// synthetic_idx.hpp), plain and gzip; each starts with fuzz_idx's mode byte. Robot-log
// seeds are logs in the layout the control task writes (plugins/dataset/robot_log/README.md).
// Checkpoint seeds are the states of the built sgd and collaborative learners after a few
// steps, in the shape fuzz_checkpoint sets its learners up for; each starts with
// fuzz_checkpoint's mode byte.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <fmt/format.h>
#include <zlib.h>

#include "colearn/checkpoint.hpp"
#include "colearn/learner.hpp"
#include "synthetic_idx.hpp"
#include "test_plugins.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) throw colearn::Error("fuzz_seeds: cannot write " + path.string());
}

std::string gzip_file(const fs::path& path) {
  const std::string gz = path.string() + ".gz";
  gzFile out = gzopen(gz.c_str(), "wb");
  const std::string plain = slurp(path);
  gzwrite(out, plain.data(), static_cast<unsigned>(plain.size()));
  gzclose(out);
  return slurp(gz);
}

void idx_seeds(const fs::path& dir) {
  const fs::path scratch = dir / "scratch";
  fs::create_directories(scratch);
  colearn::test::write_synthetic_split(scratch / "images", scratch / "labels", 4, 4, 1);
  for (const char* name : {"images", "labels"}) {
    const std::string plain = slurp(scratch / name);
    write(dir / fmt::format("{}-plain", name), std::string(1, '\0') + plain);
    write(dir / fmt::format("{}-compressed-by-target", name), std::string(1, '\1') + plain);
    write(dir / fmt::format("{}-gzip", name), std::string(1, '\0') + gzip_file(scratch / name));
  }
  fs::remove_all(scratch);
}

std::string robot_log(int joints, int rows) {
  std::string text = "t";
  for (const char* column : {"q", "q_dot"})
    for (int j = 0; j < joints; ++j) text += fmt::format(",{}{}", column, j);
  text += ",x0,x1,x2,x_dot0,x_dot1,x_dot2\n";
  for (int k = 0; k < rows; ++k) {
    text += fmt::format("{}", 0.008 * k);
    for (int j = 0; j < joints; ++j) text += fmt::format(",{}", 0.1 * k + j);
    for (int j = 0; j < joints; ++j) text += fmt::format(",{}", -0.5 * j + k);
    text += fmt::format(",0.5,0.25,0.125,{},{},{}\n", k, 2e-3 * k, -3.5e1 * k);
  }
  return text;
}

/// The state of a built learner set up for fuzz_checkpoint's shape (input 3, target 2),
/// after a few steps.
std::string learner_state(const std::string& plugin) {
  auto learner = colearn::test::make_plugin<colearn::Learner>(plugin, {{"hidden", std::vector<std::int64_t>{4, 3}}});
  colearn::ProblemShape shape;
  shape.input_dim = 3;
  shape.target_dim = 2;
  learner->setup(shape, 7);
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 0.25), y = Eigen::VectorXd::Constant(2, 0.5), r(0);
  Eigen::VectorXd diagnostics(static_cast<Eigen::Index>(learner->diagnostics().size()));
  for (int k = 0; k < 5; ++k) learner->step(colearn::TrainingSample(x, y, r), diagnostics);
  colearn::CheckpointWriter out("learner " + plugin);
  learner->save_state(out);
  return out.bytes();
}

void checkpoint_seeds(const fs::path& dir) {
  // fuzz_checkpoint's mode byte: bit 0 fixes the checksum, bit 1 the learner, bit 2 the scope.
  const std::string sgd = learner_state("sgd"), collaborative = learner_state("collaborative");
  for (int scope = 0; scope < 2; ++scope) {
    write(dir / fmt::format("sgd-scope{}", scope), std::string(1, static_cast<char>(1 | scope << 2)) + sgd);
    write(dir / fmt::format("collaborative-scope{}", scope),
          std::string(1, static_cast<char>(1 | 2 | scope << 2)) + collaborative);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir / "idx");
  fs::create_directories(dir / "robot_log");
  fs::create_directories(dir / "checkpoint");
  checkpoint_seeds(dir / "checkpoint");
  idx_seeds(dir / "idx");
  write(dir / "robot_log" / "two_joints.csv", robot_log(2, 5));
  write(dir / "robot_log" / "six_joints.csv", robot_log(6, 8));
  write(dir / "robot_log" / "trailing_empty_lines.csv", robot_log(1, 3) + "\n\n");
  return 0;
}
