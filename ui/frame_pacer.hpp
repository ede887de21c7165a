#pragma once

// Real-time pacing of the display loop (60 fps by default) with dropped frames counted.

#include <cstdint>

namespace hsc::ui {

/// The outcome of one pacing step.
struct FrameSlot {
  std::int64_t wake_ns = 0;           ///< When to present this frame (monotonic ns).
  std::int64_t next_deadline_ns = 0;  ///< The slot after it.
  std::int64_t missed = 0;            ///< Whole slots that passed unused (dropped frames).
};

/// Pure pacing rule: a frame due at deadline_ns is presented then if `now_ns` is not later;
/// otherwise the slots already gone are counted as missed and the frame takes the next slot
/// still ahead (so a late loop never tries to catch up with a burst). Real-time safe.
FrameSlot NextFrameSlot(std::int64_t deadline_ns, std::int64_t now_ns, std::int64_t period_ns);

struct PacingStats {
  std::int64_t frames = 0;   ///< Frames presented.
  std::int64_t dropped = 0;  ///< Slots missed.
  double max_late_s = 0.0;   ///< Worst wake-up lateness measured after sleeping.
};

/// Sleeps on CLOCK_MONOTONIC (absolute deadlines) from slot to slot.
class FramePacer {
 public:
  /// @throws std::invalid_argument unless 1 ≤ fps ≤ 1000.
  explicit FramePacer(double fps = 60.0);
  /// Sleeps until this frame's slot. Returns the slots missed since the previous call.
  /// Real-time safe (no allocation, no exceptions).
  std::int64_t WaitForNextFrame();
  /// Starts counting slots from now.
  void Restart();
  const PacingStats& stats() const { return stats_; }
  std::int64_t period_ns() const { return period_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t deadline_ns_ = 0;
  PacingStats stats_;
};

}  // namespace hsc::ui
