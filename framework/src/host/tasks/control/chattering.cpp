#include "host/tasks/control/chattering.hpp"

#include <cmath>
#include <complex>

#include <fmt/format.h>
#include <unsupported/Eigen/FFT>

#include "colearn/error.hpp"

namespace colearn::host::control {

TrackingMeasures tracking_measures(const Eigen::Ref<const Eigen::VectorXd>& errors) {
  TrackingMeasures out;
  if (errors.size() == 0) return out;
  out.rms_error = std::sqrt(errors.squaredNorm() / static_cast<double>(errors.size()));
  out.max_error = errors.maxCoeff();
  return out;
}

SpectralSplit spectral_split(const Eigen::Ref<const Eigen::VectorXd>& signal, double dt, double cutoff_hz) {
  constexpr double two_pi = 6.28318530717958647692;
  const Eigen::Index n = signal.size();
  SpectralSplit out;
  if (n < 2) return out;
  std::size_t padded = 1;
  while (padded < static_cast<std::size_t>(n)) padded <<= 1;
  // Hann window: a slow component's leakage into high bins falls off fast instead of as
  // 1/f^2, so a smooth command scores ~0 rather than the leakage floor.
  const double mean = signal.mean();
  std::vector<double> windowed(padded, 0.0);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double hann = 0.5 - 0.5 * std::cos(two_pi * static_cast<double>(k) / static_cast<double>(n - 1));
    windowed[static_cast<std::size_t>(k)] = (signal(k) - mean) * hann;
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spectrum;
  fft.fwd(spectrum, windowed);
  const double bin_hz = 1.0 / (dt * static_cast<double>(padded));
  // One-sided spectrum: bins 1..N/2-1 stand for +f and -f, the Nyquist bin for itself.
  for (std::size_t f = 1; f <= padded / 2; ++f) {
    const double power = (f == padded / 2 ? 1.0 : 2.0) * std::norm(spectrum[f]);
    out.total += power;
    if (static_cast<double>(f) * bin_hz > cutoff_hz) out.above += power;
  }
  return out;
}

ChatteringMeasures chattering_measures(const Eigen::Ref<const Eigen::MatrixXd>& commands, double dt,
                                       double cutoff_hz) {
  const Eigen::Index steps = commands.rows(), joints = commands.cols();
  if (steps < 3) throw Error(fmt::format("chattering measures need at least 3 steps, got {}", steps));
  if (!(cutoff_hz > 0.0 && cutoff_hz < 0.5 / dt))
    throw Error(fmt::format("chattering cut-off {} Hz must lie in (0, {}) Hz, the Nyquist band of dt = {} s", cutoff_hz,
                            0.5 / dt, dt));
  ChatteringMeasures out;
  out.d2_per_joint.resize(joints);
  out.hf_per_joint.resize(joints);
  double above = 0.0, total = 0.0;
  for (Eigen::Index j = 0; j < joints; ++j) {
    const auto u = commands.col(j);
    const Eigen::VectorXd second = u.segment(2, steps - 2) - 2.0 * u.segment(1, steps - 2) + u.segment(0, steps - 2);
    out.d2_per_joint(j) = second.cwiseAbs().mean();
    const SpectralSplit split = spectral_split(u, dt, cutoff_hz);
    out.hf_per_joint(j) = split.total > 0.0 ? split.above / split.total : 0.0;
    above += split.above;
    total += split.total;
  }
  out.d2 = joints > 0 ? out.d2_per_joint.mean() : 0.0;
  out.hf = total > 0.0 ? above / total : 0.0;
  return out;
}

}  // namespace colearn::host::control
