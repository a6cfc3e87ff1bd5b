// The `control:` section of a control experiment, validated strictly (unknown keys, types,
// ranges => config::LocatedError at FILE:LINE:COL). Every key is documented in
// docs/robot.md; the defaults here are the documented ones.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "host/config/node.hpp"
#include "host/tasks/control/trajectory.hpp"

namespace colearn::host::control {

/// `control.trajectory`: the circle C1. Exactly one of centre / centre_from_q.
struct TrajectoryConfig {
  std::optional<Eigen::Vector3d> centre;         // m, base frame
  std::optional<Eigen::VectorXd> centre_from_q;  // active joint angles whose FK is the centre, rad
  std::optional<Eigen::VectorXd> ik_guess_q;     // start of the inverse kinematics for x_d(0), rad
  double radius = 0.1;                           // m
  double period = 10.0;                          // s
  CirclePlane plane = CirclePlane::XZ;
  config::SourceLocation where;
};

/// `control.collect`: data collection around C1 with the true Jacobian.
struct CollectConfig {
  double duration = 60.0;                   // s
  double perturbation = 0.1;                // rad/s: stationary std of the added joint velocity
  double perturbation_time_constant = 0.3;  // s: low-pass time constant of that noise
  std::string log = "robot_log.csv";        // file name in the run folder
  double test_fraction = 0.2;               // tail of the log held out for evaluation
};

enum class LearningSignal { Commanded, Measured };
const char* to_string(LearningSignal signal);

enum class TrackMode { Frozen, Online };
const char* to_string(TrackMode mode);

/// `control.track`: closed-loop tracking of C1, eq. 44.
struct TrackConfig {
  double duration = 30.0;  // s
  std::vector<TrackMode> modes{TrackMode::Frozen, TrackMode::Online};
  LearningSignal learning_signal = LearningSignal::Commanded;
};

/// `control.measures`: how tracking and chattering are scored (chattering.hpp).
struct MeasuresConfig {
  double cutoff_hz = 5.0;  // Hz: power above this counts as chattering
  double skip = 0.0;       // s: initial stretch left out of every measure
};

struct ControlConfig {
  TrajectoryConfig trajectory;
  double feedback_gain = 2.0;  // a (1/s) in eq. 44, for collection and tracking
  double damping = 0.01;       // lambda (m) of the damped pseudo-inverse (tracking.hpp)
  CollectConfig collect;
  TrackConfig track;
  MeasuresConfig measures;
  bool plots = true;  // tracking plots (also off when output.plots is false)
};

/// Reads and checks `control` (a Map; Null gives an error asking for the section).
/// `joints` is the plant's r, to check the sizes of joint-angle lists.
ControlConfig parse_control(const config::Node& control, Eigen::Index joints);

}  // namespace colearn::host::control
