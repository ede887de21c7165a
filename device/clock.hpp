#pragma once

// The time source of the device loop. The loop never reads a clock directly: real time uses
// SteadyClock (CLOCK_MONOTONIC with absolute-time sleeps), tests and lockstep use
// SimulatedClock, so every timing rule (period error, watchdog leases) is testable without
// waiting.

#include <cstdint>

namespace hsc::device {

/// A monotonic clock in integer nanoseconds.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time (ns). Real-time safe.
  virtual std::int64_t NowNs() const = 0;
  /// Returns at or after deadline_ns (absolute). Real-time safe (a simulated clock jumps).
  virtual void SleepUntilNs(std::int64_t deadline_ns) = 0;
};

/// CLOCK_MONOTONIC; SleepUntilNs is clock_nanosleep(TIMER_ABSTIME), restarted on signals.
class SteadyClock final : public Clock {
 public:
  std::int64_t NowNs() const override;
  void SleepUntilNs(std::int64_t deadline_ns) override;
};

/// Time that moves only when told to: SleepUntilNs jumps to the deadline (never backwards).
class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(std::int64_t start_ns = 0) : now_ns_(start_ns) {}
  std::int64_t NowNs() const override { return now_ns_; }
  void SleepUntilNs(std::int64_t deadline_ns) override;
  /// Moves the time forward by delta_ns (≥ 0).
  void AdvanceNs(std::int64_t delta_ns);

 private:
  std::int64_t now_ns_;
};

/// Seconds to nanoseconds, rounded to the nearest nanosecond.
std::int64_t SecondsToNs(double seconds);

}  // namespace hsc::device
