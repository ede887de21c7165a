#pragma once
// What a participant model keeps between the display and the hand (device/README.md,
// "Participant models"): the frames it has been shown but not yet perceived (the visual-motor
// delay), and its own recent intentions (the efference copy) with the forward model that
// predicts the task from a perceived frame to now. Written once for every model that sees the
// task through a delay; fixed-size rings, so real-time safe.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::device::detail {

/// A frame of the task as displayed, and when it was on screen.
struct DisplayedFrame {
  double time_s = 0.0;
  core::State x = core::State::Zero();
};

/// The displayed frames waiting for the person's visual-motor delay to pass.
class DelayedFrames {
 public:
  static constexpr int kCapacity = 128;  ///< Frames remembered (> delay × display rate).

  /// A frame on screen from `time_s` on. Frames overwritten before they were perceived are lost
  /// to this person.
  void Show(double time_s, const core::State& x) {
    DisplayedFrame& frame = frames_[Slot(written_)];
    frame.time_s = time_s;
    frame.x = x;
    ++written_;
    used_ = std::max(used_, written_ - kCapacity);
  }

  /// Calls perceive(frame) for every frame whose `delay_s` has passed by `now_s`, oldest first.
  template <typename Perceive>
  void PerceiveDue(double now_s, double delay_s, Perceive&& perceive) {
    while (used_ < written_) {
      const DisplayedFrame& frame = frames_[Slot(used_)];
      if (frame.time_s + delay_s > now_s + 1e-9) break;
      perceive(frame);
      ++used_;
    }
  }

 private:
  static std::size_t Slot(std::int64_t i) { return static_cast<std::size_t>(i % kCapacity); }

  std::array<DisplayedFrame, kCapacity> frames_{};
  std::int64_t written_ = 0;  // total shown
  std::int64_t used_ = 0;     // frames [0, used_) are perceived (or lost)
};

/// The person's own recent intentions (cart accelerations, each in force from when it began),
/// and the forward model that uses them.
class EfferenceCopy {
 public:
  static constexpr int kCapacity = 64;    ///< Intentions remembered.
  static constexpr double kStepS = 0.05;  ///< Longest forward-model integration step.

  /// Intending `u` from `time_s` on.
  void Record(double time_s, double u) {
    pushes_[Slot(written_)] = Push{time_s, u};
    ++written_;
  }

  bool empty() const { return written_ == 0; }

  /// The intention in force at time t_s (0 before any).
  double IntentionAt(double t_s) const {
    const std::int64_t oldest = std::max<std::int64_t>(0, written_ - kCapacity);
    for (std::int64_t i = written_ - 1; i >= oldest; --i) {
      const Push& push = pushes_[Slot(i)];
      if (push.time_s <= t_s + 1e-12) return push.u;
    }
    return 0.0;
  }

  /// `seen` (the task at `from_s`) carried forward to `to_s` with the intentions had since:
  /// piecewise constant, each integration step ending at the next change (and at most kStepS).
  core::State Predict(const core::CartPendulumParams& task, core::State seen, double from_s,
                      double to_s) const {
    double t = from_s;
    while (to_s - t > 1e-12) {
      double step_end = std::min(to_s, t + kStepS);
      const std::int64_t oldest = std::max<std::int64_t>(0, written_ - kCapacity);
      for (std::int64_t i = written_ - 1; i >= oldest; --i) {
        const Push& push = pushes_[Slot(i)];
        if (push.time_s <= t + 1e-12) break;
        step_end = std::min(step_end, push.time_s);
      }
      seen = core::Rk4Step(task, seen, IntentionAt(t), step_end - t);
      t = step_end;
    }
    return seen;
  }

 private:
  struct Push {
    double time_s = 0.0;
    double u = 0.0;
  };
  static std::size_t Slot(std::int64_t i) { return static_cast<std::size_t>(i % kCapacity); }

  std::array<Push, kCapacity> pushes_{};  // ring: the intentions and when they began
  std::int64_t written_ = 0;
};

}  // namespace hsc::device::detail
