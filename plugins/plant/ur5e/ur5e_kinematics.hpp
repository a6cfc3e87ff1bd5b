// UR5e forward kinematics and position Jacobian from the standard DH parameters
// (SPEC.md section 6). Free functions over fixed-size Eigen types: no allocation.
#pragma once

#include <array>

#include <Eigen/Core>

namespace colearn::ur5e {

/// Standard (distal) Denavit-Hartenberg parameters of the UR5e, metres and radians.
/// Frame i+1 follows frame i by Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i); frame 0 is the base.
struct DhParameters {
  std::array<double, 6> d;
  std::array<double, 6> a;
  std::array<double, 6> alpha;
};

/// The values Universal Robots publishes for the UR5e.
DhParameters ur5e_dh();

using JointVector = Eigen::Matrix<double, 6, 1>;
using PositionJacobian = Eigen::Matrix<double, 3, 6>;

/// Flange position x (3, metres, base frame 0) at joint angles q (6, rad).
/// Paper eq. 41 relates it to the velocities: x_dot = J(q) q_dot.
void flange_position(const DhParameters& dh, const JointVector& q, Eigen::Vector3d& x);

/// Flange position x (3) and its position Jacobian J = dx/dq (3 x 6) at q (6).
/// Column i is z_i x (x - o_i), with z_i, o_i the axis and origin of DH frame i.
void flange_position_jacobian(const DhParameters& dh, const JointVector& q, Eigen::Vector3d& x,
                              PositionJacobian& jacobian);

}  // namespace colearn::ur5e
