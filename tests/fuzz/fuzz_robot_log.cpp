// Fuzz target: the robot_log dataset plugin (plugins/dataset/robot_log), loaded once
// through the host's real plugin loader, reading the input as a robot log CSV. Expected:
// a dataset whose every sample is finite (a run trains on what it returns), or a
// colearn::Error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "colearn/dataset.hpp"
#include "colearn/error.hpp"
#include "fuzz_support.hpp"
#include "test_plugins.hpp"

namespace {

void check_finite(const colearn::Dataset& data) {
  const colearn::DatasetInfo info = data.info();
  Eigen::VectorXd x(info.input_dim), y(info.target_dim), r(info.regressor_dim);
  for (colearn::Split split : {colearn::Split::Train, colearn::Split::Test})
    for (std::size_t i = 0; i < data.size(split); ++i) {
      data.input(split, i, x);
      data.target(split, i, y);
      data.regressor(split, i, r);
      if (!x.allFinite() || !y.allFinite() || !r.allFinite()) __builtin_trap();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = (colearn::fuzz::scratch_dir("robot_log") / "log.csv").string();
  colearn::fuzz::write_file(path, data, size);
  try {
    const auto dataset = colearn::test::make_plugin<colearn::Dataset>("robot_log", {{"file", path}});
    check_finite(*dataset);
  } catch (const colearn::Error&) {
  }
  return 0;
}
