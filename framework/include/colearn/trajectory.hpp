// colearn SDK: the trajectory plugin interface (the reference a closed loop tracks).
//
// A trajectory gives the desired task-space position x_d(t) and velocity x_dot_d(t), and
// joint angles near its start x_d(0), from which the control task finds the starting pose
// by inverse kinematics on the plant's true model (so tracking starts with zero error).
//
// Spec apart from state: the constructor reads and checks Params; setup() resolves what
// depends on the plant (e.g. a centre given as joint angles) and checks sizes. at() is
// called once per period and must allocate nothing. A trajectory has no state: at() is a
// function of t alone (const), so a resumed control run needs nothing from it.
#pragma once

#include <string>

#include <Eigen/Core>

#include "colearn/export.hpp"
#include "colearn/plant.hpp"

namespace colearn {

class COLEARN_EXPORT Trajectory {
 public:
  virtual ~Trajectory() = default;

  /// Prepares the trajectory for `plant`: reads plant.info() (joints, task_dim) and may
  /// call plant.kinematics() (forward kinematics of joint-angle parameters). The reference
  /// is valid during the call only. Throws ConfigError(param, expected) for a parameter
  /// that does not fit the plant (a joint-angle list of the wrong size), colearn::Error
  /// for a plant it cannot serve.
  virtual void setup(const Plant& plant) = 0;

  /// x_d(t) and x_dot_d(t) (task_dim each, preallocated by the host), t >= 0 in s.
  virtual void at(double t, Eigen::Ref<Eigen::VectorXd> x_d, Eigen::Ref<Eigen::VectorXd> x_dot_d) const = 0;

  /// Joint angles (r) near x_d(0): where the host's inverse kinematics for the starting
  /// pose begins.
  virtual void start_guess(Eigen::Ref<Eigen::VectorXd> q) const = 0;

  /// One line for the run log and summary.json: the shape and its resolved settings.
  virtual std::string describe() const = 0;
};

}  // namespace colearn
