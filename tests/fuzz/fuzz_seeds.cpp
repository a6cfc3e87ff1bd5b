// Writes the seed corpora of the IDX and robot-log fuzz targets (the others take the
// repository's files as they are; tests/fuzz/run_fuzzers.sh):
//   fuzz_seeds DIR   ->  DIR/idx/*, DIR/robot_log/*
// IDX seeds are the test suite's synthetic MNIST-format files (tests/support/
// synthetic_idx.hpp), plain and gzip; each starts with fuzz_idx's mode byte. Robot-log
// seeds are logs in the layout the control task writes (plugins/dataset/robot_log/README.md).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <fmt/format.h>
#include <zlib.h>

#include "synthetic_idx.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir / "idx");
  fs::create_directories(dir / "robot_log");
  idx_seeds(dir / "idx");
  write(dir / "robot_log" / "two_joints.csv", robot_log(2, 5));
  write(dir / "robot_log" / "six_joints.csv", robot_log(6, 8));
  write(dir / "robot_log" / "trailing_empty_lines.csv", robot_log(1, 3) + "\n\n");
  return 0;
}
