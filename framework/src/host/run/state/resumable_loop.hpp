// The one checkpointing service of a run's resumable loops: the supervised loop's samples, a
// control run's collection and tracking periods. Each loop says what it carries and asks at
// the top of every step; where and when checkpoints are written is decided here, once.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>

#include "host/run/state/run_checkpoint.hpp"

namespace colearn::host::run {

/// While it lives, the loop's records (`save`) go into every checkpoint the run writes. At
/// the top of step k the loop calls proceed(k, stop): with `stop` set (interrupted,
/// preempted) the checkpoint is written exactly there, so a resume continues with step k,
/// and the loop leaves; otherwise a checkpoint that is due (its clock polled every 64 steps)
/// is written. `before_write` brings the loop's carried state up to date first (a clock).
/// Without a run's checkpoints (a loop in a unit test) it writes nothing.
class ResumableLoop {
 public:
  ResumableLoop(RunCheckpoints* checkpoints, RunCheckpoints::Part save, std::function<void()> before_write = {})
      : checkpoints_(checkpoints),
        before_write_(std::move(before_write)),
        registration_(checkpoints ? checkpoints->add(std::move(save)) : RunCheckpoints::Registration{}) {}

  /// False when the loop must stop at step `step` (its checkpoint written); true to go on.
  bool proceed(std::uint64_t step, bool stop) {
    if (stop) {
      write();
      return false;
    }
    if ((step & 63) == 0 && checkpoints_ && checkpoints_->due()) write();
    return true;
  }

  /// A checkpoint now, with the loop's state brought up to date.
  void write() {
    if (!checkpoints_) return;
    if (before_write_) before_write_();
    checkpoints_->write();
  }

 private:
  RunCheckpoints* checkpoints_;
  std::function<void()> before_write_;
  RunCheckpoints::Registration registration_;
};

}  // namespace colearn::host::run
