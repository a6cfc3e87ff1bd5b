// What every learner step of every loop (an epoch of supervised training, a control
// period of online tracking) is watched for: the convergence certificate diagnostics, a
// step that diverged, and a requested interrupt. One class, so both loops count and stop
// the same way.
#pragma once

#include <algorithm>
#include <atomic>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colearn/learner.hpp"
#include "host/run/files/metrics_table.hpp"
#include "host/run/run_context.hpp"

namespace colearn::host::run {

/// Folds certificate records into summary.convergence under `prefix` + name: minimum over
/// the run, counts summed (a control task's offline and online stretches add up).
inline void merge_certificates(const std::vector<CertificateRecord>& records, RunSummary& summary,
                               const std::string& prefix = "") {
  for (const CertificateRecord& r : records) {
    CertificateRecord& into = summary.convergence[prefix + r.name];
    into.name = prefix + r.name;
    into.min_value = std::min(into.min_value, r.min_value);
    into.violating_steps += r.violating_steps;
    into.steps_checked += r.steps_checked;
  }
}

class StepObserver {
 public:
  /// `specs`: the learner's diagnostics; `interrupted`: the run's flag (nullptr: never).
  StepObserver(const std::vector<DiagnosticSpec>& specs, const std::atomic<bool>* interrupted)
      : interrupted_(interrupted) {
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (!specs[i].certificate) continue;
      columns_.push_back(static_cast<Eigen::Index>(i));
      certificates_.push_back(CertificateRecord{specs[i].name});
    }
  }

  /// Poll before each step: finish the current one, then stop.
  bool interrupt_requested() const { return interrupted_ && interrupted_->load(std::memory_order_relaxed); }

  /// One step's outcome: folds its certificate diagnostics; false when the step diverged
  /// (non-finite error or weights). Allocates nothing.
  bool observe(StepStatus status, const Eigen::Ref<const Eigen::VectorXd>& diagnostics) {
    for (std::size_t k = 0; k < certificates_.size(); ++k) certificates_[k].observe(diagnostics(columns_[k]));
    return status != StepStatus::NonFinite;
  }

  const std::vector<CertificateRecord>& certificates() const { return certificates_; }
  /// The records themselves, for a run checkpoint to save and restore.
  std::vector<CertificateRecord>& records() { return certificates_; }

  void merge_into(RunSummary& summary, const std::string& prefix = "") const {
    merge_certificates(certificates_, summary, prefix);
  }

 private:
  const std::atomic<bool>* interrupted_;
  std::vector<Eigen::Index> columns_;  // of the certificate diagnostics in the step's vector
  std::vector<CertificateRecord> certificates_;
};

}  // namespace colearn::host::run
