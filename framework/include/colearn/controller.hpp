// colearn SDK: the controller plugin interface (the control law of a closed loop).
//
// At every sample period the control task hands the controller the time, the measured
// state (q, x), the reference (x_d, x_dot_d) and a Jacobian estimate (the learner's
// control output while tracking; the plant's true Jacobian while collecting data), and
// the controller writes the joint-velocity command q_dot_cmd. After the period, for online
// learning, it also gives the feedback error the learner learns from (paper eq. 47).
//
// Spec apart from state: the constructor reads and checks Params; setup() allocates every
// buffer once for the loop's sizes. command() and feedback_error() must then allocate
// nothing (they are called once per period; the host makes no per-element virtual call).
#pragma once

#include <string>

#include <Eigen/Core>

#include "colearn/export.hpp"

namespace colearn {

class CheckpointReader;
class CheckpointWriter;

/// Sizes and timing of the loop a controller is set up for.
struct ControlShape {
  Eigen::Index joints = 0;     // r: size of q and q_dot_cmd
  Eigen::Index task_dim = 0;   // size of x, x_d, x_dot_d (3: an end-effector position)
  double sample_period = 0.0;  // s
};

/// What the controller sees at step k. The references point at host-owned buffers that
/// are valid during the call only.
struct ControlInput {
  ControlInput(double t_, const Eigen::Ref<const Eigen::VectorXd>& q_, const Eigen::Ref<const Eigen::VectorXd>& x_,
               const Eigen::Ref<const Eigen::VectorXd>& x_d_, const Eigen::Ref<const Eigen::VectorXd>& x_dot_d_,
               const Eigen::Ref<const Eigen::MatrixXd>& jacobian_)
      : t(t_), q(q_), x(x_), x_d(x_d_), x_dot_d(x_dot_d_), jacobian(jacobian_) {}

  double t;                                   // s, time of step k (k * sample_period)
  Eigen::Ref<const Eigen::VectorXd> q;        // measured joint angles at the start of the period, rad (r)
  Eigen::Ref<const Eigen::VectorXd> x;        // measured task position, m (task_dim)
  Eigen::Ref<const Eigen::VectorXd> x_d;      // desired position x_d(t), m (task_dim)
  Eigen::Ref<const Eigen::VectorXd> x_dot_d;  // desired velocity x_dot_d(t), m/s (task_dim)
  /// The Jacobian estimate dx/dq at q (task_dim x r, column-major): J_hat while tracking,
  /// the plant's true J while collecting.
  Eigen::Ref<const Eigen::MatrixXd> jacobian;
};

class COLEARN_EXPORT Controller {
 public:
  virtual ~Controller() = default;

  /// Allocates all state for `shape`. Throws colearn::Error if the shape cannot be served
  /// (e.g. a law written for task_dim 3 set up for another).
  virtual void setup(const ControlShape& shape) = 0;

  /// Called before each closed-loop run (data collection, each tracking mode): forget any
  /// state of a previous run (filters, integrators). Stateless laws need not override it.
  virtual void reset() {}

  /// What reset() forgets, for a run checkpoint between periods (colearn resume): a law
  /// that carries state from one period to the next (a filter, an integrator) writes it
  /// here and reads it back in load_state() (called after reset()), so the resumed loop
  /// commands exactly what the uninterrupted one would. Stateless laws (whatever
  /// command() keeps is overwritten by the next command()) need not override them.
  virtual void save_state(CheckpointWriter& /*out*/) const {}
  virtual void load_state(const CheckpointReader& /*in*/) {}

  /// The command for this period into `q_dot_cmd` (size r, preallocated by the host).
  virtual void command(const ControlInput& in, Eigen::Ref<Eigen::VectorXd> q_dot_cmd) = 0;

  /// Online learning (eq. 47): after the period that started with `in`, the task-space
  /// error the learner's controlling output learns from, given the velocity `x_dot`
  /// measured over the period. For a law that asks for the task velocity
  /// v = x_dot_d - a (x - x_d) this is x_dot - v. Writes task_dim values into `eps`.
  virtual void feedback_error(const ControlInput& in, const Eigen::Ref<const Eigen::VectorXd>& x_dot,
                              Eigen::Ref<Eigen::VectorXd> eps) const = 0;

  /// One line for the run log and summary.json: the law and its settings.
  virtual std::string describe() const = 0;
};

}  // namespace colearn
