// The desired task-space trajectory: the circle C1 of the paper's tracking experiment.
#pragma once

#include <string>

#include <Eigen/Core>

namespace colearn::host::control {

enum class CirclePlane { XY, YZ, XZ };
const char* to_string(CirclePlane plane);
/// "xy" | "yz" | "xz"; false if `text` is none of them.
bool circle_plane_from_string(const std::string& text, CirclePlane& plane);

/// x_d(t) = centre + radius (cos(w t) u + sin(w t) v), w = 2 pi / period, where (u, v) are
/// the plane's axes in order (xz: u = x, v = z). Starts at centre + radius u.
struct Circle {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // m
  double radius = 0.1;                               // m
  double period = 10.0;                              // s
  CirclePlane plane = CirclePlane::XZ;

  /// x_d(t) (3, m) and x_dot_d(t) (3, m/s), analytic.
  void at(double t, Eigen::Vector3d& position, Eigen::Vector3d& velocity) const;
};

}  // namespace colearn::host::control
