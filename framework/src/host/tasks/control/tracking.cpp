#include "host/tasks/control/tracking.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "colearn/plant_signals.hpp"
#include "colearn/resolved_rate.hpp"
#include "host/base/csv_table.hpp"
#include "host/run/state/training_state.hpp"
#include "host/run/training/step_observer.hpp"
#include "host/run/state/resumable_loop.hpp"

namespace colearn::host::control {

Eigen::VectorXd inverse_kinematics(const Plant& plant, const Eigen::Vector3d& target, const Eigen::VectorXd& guess) {
  const Eigen::Index r = plant.info().joints;
  if (guess.size() != r)
    throw Error(fmt::format("inverse kinematics: wrong guess size: expected {} joint angles, got {}", r, guess.size()));
  Eigen::VectorXd q = guess, step(r);
  Eigen::VectorXd x(3);
  Eigen::MatrixXd jacobian(3, r);
  DampedPseudoInverse inverse(1e-3);
  double miss = INFINITY;
  for (int iteration = 0; iteration < 200; ++iteration) {
    plant.kinematics(q, x, jacobian);
    const Eigen::Vector3d residual = target - Eigen::Vector3d(x(0), x(1), x(2));
    miss = residual.norm();
    if (miss < 1e-9) return q;
    inverse.solve(jacobian, residual, step);
    q += step;
  }
  throw Error(fmt::format("inverse kinematics: no joint angles reach ({:.4f}, {:.4f}, {:.4f}) m from the guess "
                          "(still {:.3g} m away after 200 steps): the trajectory's start leaves the workspace, or pick "
                          "another ik_guess_q / centre_from_q",
                          target(0), target(1), target(2), miss));
}

void append_signal_columns(const std::vector<std::string>& names, std::vector<std::string>& columns) {
  for (const std::string& name : names) {
    if (name.empty() || std::find(columns.begin(), columns.end(), name) != columns.end())
      throw Error(fmt::format("the plant reports a signal named '{}', which {} of the tracking table: rename it in the "
                              "plant's PlantSignals::signal_names()",
                              name, name.empty() ? "cannot be a column" : "is already a column"));
    columns.push_back(name);
  }
}

std::string tracking_in_progress(const CheckpointReader& in) {
  return in.has("control.track.mode") ? in.get_string("control.track.mode") : "";
}

namespace {

/// Where each quantity sits in a tracking row, found by column name once.
struct TrackingColumns {
  Eigen::Index time = 0, x = 0, x_d = 0, error = 0, error_norm = 0;  // x, x_d, error: 3 columns each
  Eigen::Index command = 0, diagnostics = 0, signals = 0;            // the first of r, its specs', the plant's
};

Eigen::Index column_of(const std::vector<std::string>& columns, const std::string& name) {
  return static_cast<Eigen::Index>(std::find(columns.begin(), columns.end(), name) - columns.begin());
}

/// The tracking loop's state: the table, every buffer sized once, the certificate watch.
/// One object per track() call; period() is one control period and allocates nothing.
class TrackingLoop {
 public:
  TrackingLoop(Plant& plant, Controller& controller, const Trajectory& trajectory, Learner& learner,
               ClosedLoopLearner& closed_loop, const RobotLogNormaliser& normaliser, const TrackingSetup& setup,
               const std::atomic<bool>* interrupted)
      : plant_(plant),
        controller_(controller),
        trajectory_(trajectory),
        learner_(learner),
        closed_loop_(closed_loop),
        normaliser_(normaliser),
        setup_(setup),
        info_(plant.info()),
        r_(info_.joints),
        dt_(info_.sample_period),
        steps_(static_cast<Eigen::Index>(std::llround(setup.duration / dt_))),
        online_(setup.mode == TrackMode::Online),
        mode_name_(to_string(setup.mode)),
        specs_(learner.diagnostics()),
        plant_signals_(dynamic_cast<const PlantSignals*>(&plant)),
        // Frozen tracking takes no learner step: no certificate to watch, only the interrupt.
        observer_(online_ ? specs_ : std::vector<DiagnosticSpec>{}, interrupted),
        now_(info_),
        next_(info_),
        outputs_(3 * r_, static_cast<Eigen::Index>(learner.output_names().size())),
        input_(r_),
        q_dot_cmd_(r_),
        diagnostics_(static_cast<Eigen::Index>(specs_.size())),
        eps_(3),
        control_(static_cast<Eigen::Index>(closed_loop.control_output())) {
    name_columns();
    record_.rows.setZero(steps_, static_cast<Eigen::Index>(record_.columns.size()));
    signal_values_.resize(static_cast<Eigen::Index>(record_.columns.size()) - at_.signals);
    diagnostics_.setConstant(NAN);
  }

  Eigen::Index steps() const { return steps_; }
  TrackingRecord& record() { return record_; }
  run::StepObserver& observer() { return observer_; }

  /// The plant and controller from their start, or from `in`'s records of this mode.
  void start(const CheckpointReader* in) {
    controller_.reset();
    plant_.reset(setup_.q_start, setup_.seed);
    if (in && tracking_in_progress(*in) == mode_name_) resume(*in);
    plant_.measure(now_);  // the measurement after the last period: a function of the plant's state
  }

  /// The carry at the start of period steps_done: what a checkpoint written there holds.
  void save(CheckpointWriter& out) {
    out.put_string("control.track.mode", mode_name_);
    out.put_int("control.track.steps", steps_);
    out.put_int("control.track.step", record_.steps_done);
    save_rows(out, "control.track.rows", record_.rows, record_.steps_done);
    out.put_matrix("control.track.diagnostics", diagnostics_);
    run::save_certificates(out, "control.track", observer_.records());
    save_plant(out, plant_);
    save_controller(out, controller_);
  }

  /// Control period k: command, apply, measure, and online the learner's step. False when
  /// the run stops here (diverged), with the record saying why.
  bool period(Eigen::Index k) {
    const double t = static_cast<double>(k) * dt_;
    trajectory_.at(t, x_d_, x_dot_d_);
    x_ = now_.x;
    normaliser_.apply(now_.q, input_);
    learner_.predict(input_, outputs_);
    const Eigen::Map<const Eigen::MatrixXd> j_hat(outputs_.col(control_).data(), 3, r_);
    const Eigen::Vector3d error = x_ - x_d_;
    const ControlInput in(t, now_.q, x_, x_d_, x_dot_d_, j_hat);
    controller_.command(in, q_dot_cmd_);

    auto row = record_.rows.row(k);
    row(at_.time) = t;
    row.segment<3>(at_.x) = x_.transpose();
    row.segment<3>(at_.x_d) = x_d_.transpose();
    row.segment<3>(at_.error) = error.transpose();
    row(at_.error_norm) = error.norm();
    row.segment(at_.command, r_) = q_dot_cmd_.transpose();
    record_.steps_done = k + 1;
    if (!q_dot_cmd_.allFinite())
      return stop(fmt::format("{} tracking: the command became non-finite at t = {} s", mode_name_, t));

    plant_.apply(q_dot_cmd_);
    plant_.measure(next_);
    if (plant_signals_) {
      plant_signals_->signals(signal_values_);
      row.segment(at_.signals, signal_values_.size()) = signal_values_.transpose();
    }
    if (online_) {
      // Eq. 47: the feedback error over the period just ended, from x_k and x_d(t_k) at
      // its start and the velocity measured over it, as the control law defines it.
      controller_.feedback_error(in, next_.x_dot, eps_);
      const Eigen::VectorXd& signal = setup_.learning_signal == LearningSignal::Commanded ? q_dot_cmd_ : next_.q_dot;
      const TrainingSample sample(input_, next_.x_dot, signal);
      const StepStatus status = closed_loop_.step_closed_loop(sample, eps_, diagnostics_);
      row.segment(at_.diagnostics, diagnostics_.size()) = diagnostics_.transpose();
      if (!observer_.observe(status, diagnostics_))
        return stop(fmt::format("online tracking: the learner's update became non-finite at t = {} s", t));
    }
    std::swap(now_, next_);
    return true;
  }

 private:
  void name_columns() {
    std::vector<std::string>& columns = record_.columns;
    columns = {"t", "x0", "x1", "x2", "x_d0", "x_d1", "x_d2", "error0", "error1", "error2", "error_norm"};
    for (Eigen::Index j = 0; j < r_; ++j) columns.push_back(fmt::format("q_dot_cmd{}", j));
    const Eigen::Index first_diagnostic = static_cast<Eigen::Index>(columns.size());
    if (online_)
      for (const DiagnosticSpec& spec : specs_) columns.push_back(spec.name);
    // A plant's own per-period signals (colearn/plant_signals.hpp), after everything else.
    at_.signals = static_cast<Eigen::Index>(columns.size());
    if (plant_signals_) append_signal_columns(plant_signals_->signal_names(), columns);
    at_.time = column_of(columns, "t");
    at_.x = column_of(columns, "x0");
    at_.x_d = column_of(columns, "x_d0");
    at_.error = column_of(columns, "error0");
    at_.error_norm = column_of(columns, "error_norm");
    at_.command = column_of(columns, "q_dot_cmd0");
    at_.diagnostics = first_diagnostic;
    record_.error_norm_column = at_.error_norm;
    record_.first_command_column = at_.command;
  }

  void resume(const CheckpointReader& in) {
    if (in.get_int("control.track.steps") != steps_)
      in.fail(fmt::format("written for {} tracking periods; this run tracks {}", in.get_int("control.track.steps"),
                          steps_));
    record_.steps_done = load_rows(in, "control.track.rows", record_.rows);
    if (in.get_int("control.track.step") != record_.steps_done)
      in.fail("damaged tracking records (step and rows disagree)");
    in.get_matrix("control.track.diagnostics", diagnostics_);
    run::load_certificates(in, "control.track", observer_.records());
    load_plant(in, plant_);
    load_controller(in, controller_);
  }

  bool stop(std::string message) {
    record_.diverged = true;
    record_.message = std::move(message);
    return false;
  }

  Plant& plant_;
  Controller& controller_;
  const Trajectory& trajectory_;
  Learner& learner_;
  ClosedLoopLearner& closed_loop_;
  const RobotLogNormaliser& normaliser_;
  const TrackingSetup& setup_;
  const PlantInfo info_;
  const Eigen::Index r_;
  const double dt_;
  const Eigen::Index steps_;
  const bool online_;
  const std::string mode_name_;
  const std::vector<DiagnosticSpec>& specs_;
  const PlantSignals* plant_signals_;
  run::StepObserver observer_;
  TrackingRecord record_;
  TrackingColumns at_;
  PlantMeasurement now_, next_;
  Eigen::MatrixXd outputs_;
  Eigen::VectorXd input_, q_dot_cmd_, diagnostics_, eps_, signal_values_;
  Eigen::Vector3d x_, x_d_, x_dot_d_;
  const Eigen::Index control_;
};

}  // namespace

TrackingRecord track(Plant& plant, Controller& controller, const Trajectory& trajectory, Learner& learner,
                     ClosedLoopLearner& closed_loop, const RobotLogNormaliser& normaliser, const TrackingSetup& setup,
                     const std::atomic<bool>* interrupted, const LoopCheckpoints& checkpoints) {
  TrackingLoop loop(plant, controller, trajectory, learner, closed_loop, normaliser, setup, interrupted);
  loop.start(checkpoints.resume);
  TrackingRecord& record = loop.record();
  run::ResumableLoop resumable(checkpoints.checkpoints, [&](CheckpointWriter& out) { loop.save(out); });
  const Eigen::Index steps = loop.steps();
  for (Eigen::Index k = record.steps_done; k < steps; ++k) {
    if (!resumable.proceed(static_cast<std::uint64_t>(k), loop.observer().interrupt_requested())) {
      record.interrupted = true;
      record.message = fmt::format("interrupted at tracking step {} of {}", k, steps);
      break;
    }
    if (!loop.period(k)) break;
  }
  record.rows.conservativeResize(record.steps_done, Eigen::NoChange);
  record.certificates = loop.observer().certificates();
  return std::move(record);
}

std::string to_csv(const std::vector<std::string>& columns, const Eigen::Ref<const Eigen::MatrixXd>& rows) {
  base::CsvWriter out;
  out.row(columns);
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    for (Eigen::Index c = 0; c < rows.cols(); ++c) out.number(rows(i, c));
    out.end_row();
  }
  return out.str();
}

}  // namespace colearn::host::control
