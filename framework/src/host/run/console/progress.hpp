// A one-line progress display on a terminal (stderr): phase, epoch, rate, ETA. Redrawn at
// most ~5 times a second; silent when stderr is not a terminal or when disabled (quiet
// runs, sweeps). Never written to run.log.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace colearn::host::run {

class Progress {
 public:
  /// enabled: draw at all (false for --quiet and for runs inside a sweep). Drawing also
  /// requires stderr to be a terminal.
  explicit Progress(bool enabled = false);

  /// Starts a stretch of work of `total` units of `unit` ("samples", "steps"); the rate
  /// and ETA are over the whole stretch. `label` like "pretrain epoch 3/10".
  void start(std::string label, std::size_t total, std::string unit);
  /// Changes the label within a stretch (a new epoch) without restarting the clock.
  void set_label(std::string label) { label_ = std::move(label); }
  /// Marks `done` units finished in the current stretch. Cheap: checks the clock only
  /// every few calls, formats only when redrawing (into a fixed buffer).
  void update(std::size_t done) {
    done_ = done;
    if (active_ && (++calls_ & 63u) == 0) maybe_draw();
  }
  /// Clears the line (call before printing anything else to stderr, and at the end).
  void finish();
  bool active() const { return active_; }

 private:
  void maybe_draw();
  bool active_ = false;
  std::string label_, unit_;
  std::size_t total_ = 0, done_ = 0;
  unsigned calls_ = 0;
  std::chrono::steady_clock::time_point started_, last_draw_;
  bool drawn_ = false;
};

}  // namespace colearn::host::run
