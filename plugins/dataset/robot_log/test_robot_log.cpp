// The robot_log dataset through the built plugin: splits, normalisation, and strict
// refusals of malformed logs with FILE:LINE.
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "test_plugins.hpp"

using colearn::Dataset;
using colearn::ParamValue;
using colearn::Split;
using colearn::test::make_plugin;
using colearn::test::TempDir;

namespace {

const std::string kHeader = "t,q0,q1,q_dot0,q_dot1,x0,x1,x2,x_dot0,x_dot1,x_dot2\n";

/// Five rows of a 2-joint log: q0 = k, q1 = 2k + 1, q_dot = (10 + k, -k), x_dot = (k, 2k, 3k).
std::string five_rows() {
  std::string text = kHeader;
  for (int k = 0; k < 5; ++k)
    text += fmt::format("{},{},{},{},{},0.5,0.25,0.125,{},{},{}\n", 0.01 * k, k, 2 * k + 1, 10 + k, -k, k, 2 * k, 3 * k);
  return text;
}

std::unique_ptr<Dataset, colearn::host::PluginDeleter> open(const std::string& path,
                                                             std::map<std::string, ParamValue> extra = {}) {
  extra["file"] = path;
  return make_plugin<Dataset>("robot_log", extra);
}

}  // namespace

TEST_CASE("robot_log: tail split, normalised inputs, targets and regressors", "[robot_log]") {
  TempDir tmp;
  const std::string path = tmp.write("log.csv", five_rows());
  auto data = open(path, {{"test_fraction", 0.4}});
  const auto info = data->info();
  CHECK(info.input_dim == 2);
  CHECK(info.target_dim == 3);
  CHECK(info.regressor_dim == 2);
  CHECK(info.num_classes == 0);
  REQUIRE(data->size(Split::Train) == 3);
  REQUIRE(data->size(Split::Test) == 2);
  // Training q0 = 0, 1, 2: mean 1, population std sqrt(2/3).
  Eigen::VectorXd x(2), y(3), r(2);
  data->input(Split::Train, 0, x);
  CHECK(x(0) == Approx(-1.0 / std::sqrt(2.0 / 3.0)));
  CHECK(x(1) == Approx(-2.0 / std::sqrt(8.0 / 3.0)));
  data->input(Split::Test, 1, x);  // row 4: q0 = 4
  CHECK(x(0) == Approx(3.0 / std::sqrt(2.0 / 3.0)));
  data->target(Split::Test, 1, y);
  CHECK(y == Eigen::Vector3d(4, 8, 12));
  data->regressor(Split::Train, 2, r);
  CHECK(r == Eigen::Vector2d(12, -2));
  CHECK_THAT(info.description, Catch::Contains("3 train / 2 test"));
}

TEST_CASE("robot_log: given normalisation and a separate test file", "[robot_log]") {
  TempDir tmp;
  const std::string train = tmp.write("train.csv", five_rows());
  const std::string test = tmp.write("test.csv", five_rows());
  auto data = open(train, {{"test_file", test},
                           {"input_mean", std::vector<double>{1.0, 0.0}},
                           {"input_std", std::vector<double>{2.0, 4.0}}});
  CHECK(data->size(Split::Train) == 5);
  CHECK(data->size(Split::Test) == 5);
  Eigen::VectorXd x(2);
  data->input(Split::Test, 3, x);  // q = (3, 7)
  CHECK(x(0) == 1.0);
  CHECK(x(1) == 1.75);
}

TEST_CASE("robot_log: malformed logs are refused with FILE:LINE and what was expected", "[robot_log]") {
  TempDir tmp;
  auto refuses = [&](const std::string& name, const std::string& text, const std::string& words) {
    const std::string path = tmp.write(name, text);
    CHECK_THROWS_WITH(open(path), Catch::Contains(words));
  };
  refuses("empty.csv", "", "empty.csv:1: expected a header line");
  refuses("header.csv", "t,q0,qdot0,x0,x1,x2,x_dot0,x_dot1,x_dot2\n0,1,2,3,4,5,6,7,8\n", "header.csv:1: expected the header");
  refuses("short.csv", kHeader + "0,1,2,3,4,5,6,7,8,9,10\n0,1,2,3\n", "short.csv:3: expected 11 comma-separated values");
  refuses("word.csv", kHeader + "0,1,2,3,4,5,six,7,8,9,10\n", "word.csv:2: column 7 ('x1'): expected a finite number, got 'six'");
  refuses("nan.csv", kHeader + "0,1,2,3,4,5,nan,7,8,9,10\n", "nan.csv:2: column 7");
  refuses("gap.csv", kHeader + "0,1,2,3,4,5,6,7,8,9,10\n\n0,1,2,3,4,5,6,7,8,9,10\n", "gap.csv:3: empty line");
  refuses("rows.csv", kHeader, "no data rows");
  CHECK_THROWS_WITH(open(tmp.file("absent.csv")), Catch::Contains("cannot open") && Catch::Contains("absent.csv"));
  const std::string good = tmp.write("good.csv", five_rows());
  try {
    open(good, {{"input_std", std::vector<double>{1.0}}});
    FAIL("accepted a short input_std");
  } catch (const colearn::ConfigError& e) {
    CHECK(e.param() == "input_std");
    CHECK_THAT(e.what(), Catch::Contains("one value per joint of the log (2), got 1"));
  }
  CHECK_THROWS_WITH(make_plugin<Dataset>("robot_log"), Catch::Contains("file: expected the path"));
}
