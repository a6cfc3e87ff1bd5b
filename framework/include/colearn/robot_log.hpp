// colearn SDK: the robot-log contract, written once for whoever writes a log (the control
// task's data collection, an exporter on a real arm) and whoever reads one (the
// `robot_log` dataset), and for the closed loop that must normalise its input exactly as
// training did.
//
// A log with r joints is a CSV with the header
//     t,q0,..,q{r-1},q_dot0,..,q_dot{r-1},x0,x1,x2,x_dot0,x_dot1,x_dot2   (2r + 7 columns)
// Row k holds q_k and x_k at the start of period k and q_dot_k, x_dot_k over it, so that
// x_dot_k ~ J(q_k) q_dot_k (paper eq. 41). The learner's input is q normalised per joint
// with the mean and population std of the training rows (RobotLogNormaliser).
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace colearn {

namespace robot_log {

/// Number of columns of a log with `joints` joints: 2r + 7.
inline std::size_t column_count(std::size_t joints) { return 2 * joints + 7; }
/// First column of each block (0-based): t, q, q_dot, x, x_dot.
inline Eigen::Index q_column() { return 1; }
inline Eigen::Index q_dot_column(Eigen::Index joints) { return 1 + joints; }
inline Eigen::Index x_column(Eigen::Index joints) { return 1 + 2 * joints; }
inline Eigen::Index x_dot_column(Eigen::Index joints) { return 4 + 2 * joints; }

/// The header's layout, for messages.
inline const char* layout() { return "t,q0,..,q{r-1},q_dot0,..,q_dot{r-1},x0,x1,x2,x_dot0,x_dot1,x_dot2"; }

/// Name of column `column` of a log with `joints` joints ("t", "q0", "q_dot2", "x_dot1").
inline std::string column_name(std::size_t column, std::size_t joints) {
  if (column == 0) return "t";
  const std::size_t j = column - 1;
  if (j < joints) return "q" + std::to_string(j);
  if (j < 2 * joints) return "q_dot" + std::to_string(j - joints);
  if (j < 2 * joints + 3) return "x" + std::to_string(j - 2 * joints);
  return "x_dot" + std::to_string(j - 2 * joints - 3);
}

/// Every column name, in order.
inline std::vector<std::string> columns(std::size_t joints) {
  std::vector<std::string> out;
  for (std::size_t c = 0; c < column_count(joints); ++c) out.push_back(column_name(c, joints));
  return out;
}

/// Rows used for training when the last `test_fraction` of `rows` rows is held out.
inline Eigen::Index training_rows(Eigen::Index rows, double test_fraction) {
  return rows - static_cast<Eigen::Index>(std::floor(test_fraction * static_cast<double>(rows)));
}

}  // namespace robot_log

/// The learner's input: input = (q - mean) / std per active joint.
struct RobotLogNormaliser {
  Eigen::VectorXd mean, std;

  /// Mean and population std of the training rows' joint angles (`q`: samples x r, e.g.
  /// log.topRows(n).middleCols(1, r)). A joint that never moved keeps std 1 (unscaled).
  /// A template so that every caller evaluates the very expression it passes: the
  /// numbers do not depend on a copy's alignment.
  template <class Angles>
  static RobotLogNormaliser from_training_angles(const Eigen::MatrixBase<Angles>& q) {
    RobotLogNormaliser out;
    const Eigen::Index n = q.rows();
    out.mean = q.colwise().mean().transpose();
    out.std = ((q.rowwise() - out.mean.transpose()).array().square().colwise().sum() / static_cast<double>(n))
                  .sqrt()
                  .transpose();
    for (Eigen::Index j = 0; j < out.std.size(); ++j)
      if (!(out.std(j) > 1e-12)) out.std(j) = 1.0;
    return out;
  }

  /// One sample: q (r) -> input (r). Allocates nothing.
  void apply(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> input) const {
    input = ((q - mean).array() / std.array()).matrix();
  }

  /// Many samples: q (samples x r, one per row) -> inputs (r x samples, one per column).
  template <class Angles>
  Eigen::MatrixXd apply_rows(const Eigen::MatrixBase<Angles>& q) const {
    return ((q.rowwise() - mean.transpose()).array().rowwise() / std.transpose().array()).matrix().transpose();
  }
};

}  // namespace colearn
