// The `robot_log` dataset: Jacobian-learning samples from a robot log CSV, such as the one
// the control task's data collection writes (host/control/collect.hpp) or one exported
// from a real arm. See README.md.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "colearn/dataset.hpp"
#include "colearn/error.hpp"
#include "colearn/plugin.hpp"

namespace colearn::robot_log {
namespace {

ParamSpecs robot_log_params() {
  return {
      ParamSpec::string("file", "", "the log CSV (relative paths: to the experiment file's folder)"),
      ParamSpec::string("test_file", "", "a separate log for the test split; \"\" = the tail of `file`"),
      ParamSpec::real("test_fraction", 0.2, "share of `file`'s rows (the last ones) held out for test").min(0.0).max(0.9),
      ParamSpec::real_list("input_mean", {}, "input normalisation mean per joint; [] = from the training rows")
          .with_unit("rad"),
      ParamSpec::real_list("input_std", {}, "input normalisation std per joint; [] = from the training rows")
          .min(0.0, true)
          .with_unit("rad"),
  };
}

/// One parsed log: columns as in robot_log_columns() (t, q.., q_dot.., x.., x_dot..).
struct LogTable {
  Eigen::Index joints = 0;
  Eigen::MatrixXd rows;  // (samples x columns)
};

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

std::string expected_header(Eigen::Index joints) {
  std::string h = "t";
  for (const char* group : {"q", "q_dot"})
    for (Eigen::Index j = 0; j < joints; ++j) h += fmt::format(",{}{}", group, j);
  for (const char* group : {"x", "x_dot"})
    for (int i = 0; i < 3; ++i) h += fmt::format(",{}{}", group, i);
  return h;
}

LogTable read_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("robot_log: cannot open '{}': {}", path, std::strerror(errno)));
  std::string line;
  if (!std::getline(in, line)) throw Error(fmt::format("{}:1: expected a header line, the file is empty", path));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split_commas(line);
  // t, r joint angles, r joint velocities, 3 + 3 task values.
  const Eigen::Index joints = (static_cast<Eigen::Index>(header.size()) - 7) / 2;
  if (joints < 1 || line != expected_header(joints))
    throw Error(fmt::format("{}:1: expected the header 't,q0,..,q{{r-1}},q_dot0,..,q_dot{{r-1}},x0,x1,x2,x_dot0,x_dot1,"
                            "x_dot2' (e.g. '{}'), got '{}'",
                            path, expected_header(3), line));
  const std::size_t columns = header.size();
  std::vector<double> values;
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      // Only trailing empty lines are tolerated.
      std::string rest;
      while (std::getline(in, rest))
        if (!rest.empty() && rest != "\r")
          throw Error(fmt::format("{}:{}: empty line inside the data", path, line_number));
      break;
    }
    const std::vector<std::string> cells = split_commas(line);
    if (cells.size() != columns)
      throw Error(fmt::format("{}:{}: expected {} comma-separated values (as in the header), got {}", path,
                              line_number, columns, cells.size()));
    for (std::size_t c = 0; c < columns; ++c) {
      const std::string& cell = cells[c];
      char* end = nullptr;
      errno = 0;
      const double v = cell.empty() ? NAN : std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size() || errno == ERANGE || !std::isfinite(v))
        throw Error(fmt::format("{}:{}: column {} ('{}'): expected a finite number, got '{}'", path, line_number,
                                c + 1, header[c], cell));
      values.push_back(v);
    }
  }
  const std::size_t samples = values.size() / columns;
  if (samples == 0) throw Error(fmt::format("{}: no data rows after the header", path));
  LogTable table;
  table.joints = joints;
  table.rows = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), static_cast<Eigen::Index>(samples), static_cast<Eigen::Index>(columns));
  return table;
}

/// One split, samples as columns so that each sample is contiguous.
struct SplitData {
  Eigen::MatrixXd inputs;      // r x n, normalised
  Eigen::MatrixXd targets;     // 3 x n: x_dot
  Eigen::MatrixXd regressors;  // r x n: q_dot
};

class RobotLog final : public Dataset {
 public:
  RobotLog(const Params& params, const HostContext& context) {
    const std::string file = params.get_string("file");
    if (file.empty()) throw ConfigError("file", "the path of a robot log CSV");
    const std::string path = resolve(file, context);
    const LogTable table = read_log(path);
    const Eigen::Index r = table.joints;
    const Eigen::Index n = table.rows.rows();

    Eigen::MatrixXd train_rows, test_rows;
    const std::string test_file = params.get_string("test_file");
    std::string split_text;
    if (!test_file.empty()) {
      const LogTable test = read_log(resolve(test_file, context));
      if (test.joints != r)
        throw ConfigError("test_file", fmt::format("a log with the same {} joints as '{}', got {}", r, file, test.joints));
      train_rows = table.rows;
      test_rows = test.rows;
      split_text = fmt::format("test from {}", test_file);
    } else {
      const Eigen::Index held_out = static_cast<Eigen::Index>(std::floor(params.get_real("test_fraction") * n));
      if (n - held_out < 1) throw ConfigError("test_fraction", fmt::format("at least one training row (the log has {})", n));
      train_rows = table.rows.topRows(n - held_out);
      test_rows = table.rows.bottomRows(held_out);
      split_text = fmt::format("last {} rows held out", held_out);
    }

    // Normalisation: mean and population std of the training angles, unless given.
    const auto train_q = train_rows.middleCols(1, r);
    mean_ = train_q.colwise().mean().transpose();
    std_ = ((train_q.rowwise() - mean_.transpose()).array().square().colwise().sum() /
            static_cast<double>(train_q.rows()))
               .sqrt()
               .transpose();
    for (Eigen::Index j = 0; j < r; ++j)
      if (!(std_(j) > 1e-12)) std_(j) = 1.0;  // a joint that never moved: leave it unscaled
    take_given("input_mean", params.get_real_list("input_mean"), mean_);
    take_given("input_std", params.get_real_list("input_std"), std_);

    fill(train_rows, r, train_);
    fill(test_rows, r, test_);
    info_.input_dim = r;
    info_.target_dim = 3;
    info_.regressor_dim = r;
    info_.num_classes = 0;
    info_.description = fmt::format("robot log {} ({} joints; {} train / {} test; {})", path, r, train_.inputs.cols(),
                                    test_.inputs.cols(), split_text);
  }

  DatasetInfo info() const override { return info_; }
  std::size_t size(Split split) const override { return static_cast<std::size_t>(data(split).inputs.cols()); }
  void input(Split split, std::size_t i, Eigen::Ref<Eigen::VectorXd> x) const override {
    x = data(split).inputs.col(static_cast<Eigen::Index>(i));
  }
  void target(Split split, std::size_t i, Eigen::Ref<Eigen::VectorXd> y) const override {
    y = data(split).targets.col(static_cast<Eigen::Index>(i));
  }
  void regressor(Split split, std::size_t i, Eigen::Ref<Eigen::VectorXd> r) const override {
    r = data(split).regressors.col(static_cast<Eigen::Index>(i));
  }

 private:
  static std::string resolve(const std::string& file, const HostContext& context) {
    std::filesystem::path p(file);
    if (p.is_relative() && !context.config_dir.empty()) p = std::filesystem::path(context.config_dir) / p;
    return p.string();
  }

  static void take_given(const char* name, const std::vector<double>& given, Eigen::VectorXd& out) {
    if (given.empty()) return;
    if (static_cast<Eigen::Index>(given.size()) != out.size())
      throw ConfigError(name, fmt::format("one value per joint of the log ({}), got {}", out.size(), given.size()));
    for (Eigen::Index j = 0; j < out.size(); ++j) out(j) = given[static_cast<std::size_t>(j)];
  }

  void fill(const Eigen::MatrixXd& rows, Eigen::Index r, SplitData& split) const {
    split.inputs = ((rows.middleCols(1, r).rowwise() - mean_.transpose()).array().rowwise() / std_.transpose().array())
                       .matrix()
                       .transpose();
    split.regressors = rows.middleCols(1 + r, r).transpose();
    split.targets = rows.middleCols(4 + 2 * r, 3).transpose();
  }

  const SplitData& data(Split split) const { return split == Split::Train ? train_ : test_; }

  DatasetInfo info_;
  Eigen::VectorXd mean_, std_;
  SplitData train_, test_;
};

}  // namespace
}  // namespace colearn::robot_log

COLEARN_PLUGIN(colearn::Dataset, colearn::robot_log::RobotLog, "robot_log", "1.0.0",
               "Jacobian-learning samples (q -> x_dot with regressor q_dot) from a robot log CSV",
               colearn::robot_log::robot_log_params)
