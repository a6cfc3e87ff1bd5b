// Tracking and chattering measures of one closed-loop run (SPEC.md 6: "the comparison
// must be measured, not eyeballed"). Definitions, also in docs/robot.md:
//
//   tracking error e_k = ||x_k - x_d(t_k)||  (m):   rms = sqrt(mean e_k^2),  max = max e_k
//   chatter_d2 (rad/s per step), per joint j:  mean_k |u_{k+1} - 2 u_k + u_{k-1}|  of u = q_dot_cmd_j;
//       overall: the mean over joints. A smooth command sampled at dt has d2 ~ |u''| dt^2
//       (tiny); one that flips sign every step has d2 ~ 4 |amplitude|.
//   chatter_hf (share in [0, 1]), per joint: the power of u (mean removed, Hann window,
//       zero-padded to a power of two, FFT) at frequencies above the cut-off divided by its
//       power at all frequencies above 0; overall: summed powers over joints, then the ratio.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace colearn::host::control {

struct TrackingMeasures {
  double rms_error = 0.0;  // m
  double max_error = 0.0;  // m
};

struct ChatteringMeasures {
  Eigen::VectorXd d2_per_joint;  // rad/s per step
  double d2 = 0.0;               // mean over joints
  Eigen::VectorXd hf_per_joint;  // share of power above the cut-off
  double hf = 0.0;               // over all joints
};

/// errors: (steps) of ||x - x_d||.
TrackingMeasures tracking_measures(const Eigen::Ref<const Eigen::VectorXd>& errors);

/// commands: (steps x joints), one row per control period `dt` (s); cutoff_hz below the
/// Nyquist frequency 1/(2 dt). Needs at least 3 steps.
ChatteringMeasures chattering_measures(const Eigen::Ref<const Eigen::MatrixXd>& commands, double dt, double cutoff_hz);

/// Share of the power of `signal` (mean removed, Hann window) above `cutoff_hz`, together
/// with the two sums it is the ratio of (for pooling over joints).
struct SpectralSplit {
  double above = 0.0;  // power at frequencies > cutoff
  double total = 0.0;  // power at frequencies > 0
};
SpectralSplit spectral_split(const Eigen::Ref<const Eigen::VectorXd>& signal, double dt, double cutoff_hz);

}  // namespace colearn::host::control
