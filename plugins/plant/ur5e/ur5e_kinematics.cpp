#include "ur5e_kinematics.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace colearn::ur5e {

DhParameters ur5e_dh() {
  constexpr double half_pi = 1.57079632679489661923;
  return DhParameters{{0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996},
                      {0.0, -0.425, -0.3922, 0.0, 0.0, 0.0},
                      {half_pi, 0.0, 0.0, half_pi, -half_pi, 0.0}};
}

namespace {

/// The homogeneous transform of one DH link: Rz(theta) Tz(d) Tx(a) Rx(alpha).
Eigen::Matrix4d dh_link(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d t;
  t << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0.0, sa, ca, d,                  //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

}  // namespace

void flange_position(const DhParameters& dh, const JointVector& q, Eigen::Vector3d& x) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) t = t * dh_link(q(i), dh.d[i], dh.a[i], dh.alpha[i]);
  x = t.block<3, 1>(0, 3);
}

void flange_position_jacobian(const DhParameters& dh, const JointVector& q, Eigen::Vector3d& x,
                              PositionJacobian& jacobian) {
  // Axes z_i and origins o_i of frames 0..5 (joint i turns about z_i through o_i).
  Eigen::Matrix<double, 3, 6> axis, origin;
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    axis.col(i) = t.block<3, 1>(0, 2);
    origin.col(i) = t.block<3, 1>(0, 3);
    t = t * dh_link(q(i), dh.d[i], dh.a[i], dh.alpha[i]);
  }
  x = t.block<3, 1>(0, 3);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d lever = x - origin.col(i);
    jacobian.col(i) = axis.col(i).cross(lever);
  }
}

}  // namespace colearn::ur5e
