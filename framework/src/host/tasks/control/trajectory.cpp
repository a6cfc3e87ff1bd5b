#include "host/tasks/control/trajectory.hpp"

#include <cmath>

namespace colearn::host::control {

const char* to_string(CirclePlane plane) {
  switch (plane) {
    case CirclePlane::XY: return "xy";
    case CirclePlane::YZ: return "yz";
    case CirclePlane::XZ: return "xz";
  }
  return "?";
}

bool circle_plane_from_string(const std::string& text, CirclePlane& plane) {
  if (text == "xy") plane = CirclePlane::XY;
  else if (text == "yz") plane = CirclePlane::YZ;
  else if (text == "xz") plane = CirclePlane::XZ;
  else return false;
  return true;
}

void Circle::at(double t, Eigen::Vector3d& position, Eigen::Vector3d& velocity) const {
  constexpr double two_pi = 6.28318530717958647692;
  const double w = two_pi / period;
  const double c = std::cos(w * t), s = std::sin(w * t);
  int u = 0, v = 1;
  if (plane == CirclePlane::YZ) u = 1, v = 2;
  if (plane == CirclePlane::XZ) u = 0, v = 2;
  position = centre;
  position(u) += radius * c;
  position(v) += radius * s;
  velocity.setZero();
  velocity(u) = -radius * w * s;
  velocity(v) = radius * w * c;
}

}  // namespace colearn::host::control
