// The per-epoch metrics table (metrics.csv) and the folding of per-step learner
// diagnostics into one number per epoch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "colearn/learner.hpp"

namespace colearn::host::run {

class RunFolder;

/// A tidy CSV table: fixed columns, rows appended, the whole file rewritten atomically
/// (call write() at epoch boundaries). Numbers are written in shortest round-trip form,
/// so equal doubles give equal text and a reader gets the exact double back.
class MetricsTable {
 public:
  using Cell = std::variant<double, std::string>;

  MetricsTable() = default;
  explicit MetricsTable(std::vector<std::string> columns);

  const std::vector<std::string>& columns() const { return columns_; }
  /// Index of `name`; throws colearn::Error listing the columns if absent.
  std::size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;

  /// Appends a row; throws colearn::Error if its size differs from columns().size().
  void append(std::vector<Cell> row);
  const std::vector<std::vector<Cell>>& rows() const { return rows_; }
  std::size_t size() const { return rows_.size(); }
  /// Number in (row, column), NaN if that cell is text.
  double number(std::size_t row, std::size_t column) const;

  std::string to_csv() const;
  /// Atomic rewrite of `<folder>/<file_name>`.
  void write(const RunFolder& folder, const std::string& file_name) const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<Cell>> rows_;
};

/// Folds each step's diagnostics vector into per-epoch values by each spec's Aggregate
/// (mean / min / max / last). Buffers are sized once; add() allocates nothing.
class DiagnosticFolder {
 public:
  explicit DiagnosticFolder(const std::vector<DiagnosticSpec>& specs);
  void reset();                                               // at the start of an epoch
  void add(const Eigen::Ref<const Eigen::VectorXd>& values);  // one step; size = specs.size()
  /// Folded value of diagnostic i over the steps since reset() (NaN if none).
  double value(std::size_t i) const;
  std::size_t steps() const { return steps_; }
  /// The running folds (sums for Mean) and their restoration: a checkpoint of a partly
  /// folded epoch (run/state/training_state.hpp).
  const Eigen::VectorXd& accumulator() const { return accumulator_; }
  void restore(const Eigen::VectorXd& accumulator, std::size_t steps) {
    accumulator_ = accumulator;
    steps_ = steps;
  }

 private:
  std::vector<Aggregate> aggregates_;
  Eigen::VectorXd accumulator_;
  std::size_t steps_ = 0;
};

/// Run-wide record of one certificate diagnostic (DiagnosticSpec::certificate): it must be
/// > 0 at every step (the convergence condition of eqs. 39-40 written as a margin).
struct CertificateRecord {
  std::string name;
  double min_value = std::numeric_limits<double>::infinity();
  std::uint64_t violating_steps = 0;  // steps with value <= 0 or not finite
  std::uint64_t steps_checked = 0;
  bool held() const { return steps_checked > 0 && violating_steps == 0; }
  void observe(double v) {
    ++steps_checked;
    if (!(v > 0.0)) ++violating_steps;  // NaN counts as a violation
    if (v < min_value) min_value = v;
  }
};

}  // namespace colearn::host::run
