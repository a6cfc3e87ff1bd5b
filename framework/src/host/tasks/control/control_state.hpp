// A control run's part of the run checkpoint (run/state/run_checkpoint.hpp): what the
// collection and tracking loops carry from one period to the next, and the helpers that
// nest the plant's and the controller's own states in it. docs/experiments.md, "Resuming
// a run", lists the records.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "colearn/checkpoint.hpp"
#include "colearn/controller.hpp"
#include "colearn/plant.hpp"
#include "host/run/state/run_checkpoint.hpp"

namespace colearn::host::control {

/// How a control loop takes part in the run's checkpoints: through a run::ResumableLoop on
/// `checkpoints` (run/state/resumable_loop.hpp), and it continues from `resume` when that
/// holds its records. Both null: a loop outside a run (unit tests), no checkpoints.
struct LoopCheckpoints {
  run::RunCheckpoints* checkpoints = nullptr;
  const CheckpointReader* resume = nullptr;
};

/// The plant's save_state() as the nested record "control.plant"; load_plant() restores
/// it after plant.reset() (which it overrides wholly).
void save_plant(CheckpointWriter& out, const Plant& plant);
void load_plant(const CheckpointReader& in, Plant& plant);
/// The controller's save_state() as the nested record "control.controller"; load after reset().
void save_controller(CheckpointWriter& out, const Controller& controller);
void load_controller(const CheckpointReader& in, Controller& controller);

/// The first `rows` rows of a loop's table as record `name`, and back into the top rows
/// of `table` (refusing a record of another width or more rows than the table has).
/// Returns the number of rows read.
void save_rows(CheckpointWriter& out, const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& table,
               Eigen::Index rows);
Eigen::Index load_rows(const CheckpointReader& in, const std::string& name, Eigen::MatrixXd& table);

/// Reads a table written by to_csv() (tracking.hpp) back exactly (shortest round-trip
/// numbers): checks its header against `columns`; throws colearn::Error naming the file
/// and line for anything else.
Eigen::MatrixXd read_csv_table(const std::string& path, const std::vector<std::string>& columns);

}  // namespace colearn::host::control
