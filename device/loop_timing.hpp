#pragma once

// The device loop's real-time period error next to a bare clock_nanosleep 1 kHz loop measured
// in the same run (DESIGN §9: device p99 within 1.2× of the bare loop's), for
// `hsc check-timing` and the hsc_device_loop_timing tool. Both run on one thread with the same
// real-time setup, in alternating blocks so that load on the machine falls on both alike. The
// device loop runs as in nact3d-device: enabled, a simulated arm with a synthetic participant,
// and a host thread sending a FilterCommand and a TaskState every 1/60 s and collecting the
// samples.

#include <cstdint>

#include "hsc/device/messages.hpp"
#include "hsc/device/period_stats.hpp"
#include "hsc/device/real_time.hpp"

namespace hsc::device {

struct LoopTimingOptions {
  double seconds = 30.0;       ///< Of each loop (so the run takes twice as long).
  double block_seconds = 1.0;  ///< Length of each alternating block.
  int priority = 80;           ///< SCHED_FIFO priority asked for the loop thread.
  /// After the run, munlockall() if mlockall was granted (for a caller that goes on with other
  /// work, e.g. check-timing); the tool keeps the lock.
  bool unlock_after = false;
};

struct LoopTimingResult {
  explicit LoopTimingResult(double period_s) : bare(period_s), device(period_s) {}
  PeriodStats bare;    ///< The bare clock_nanosleep loop.
  PeriodStats device;  ///< The device loop.
  RealTimeGrant grant;
  DeviceStatus status;  ///< The loop's status at the end.
  std::uint64_t samples_collected = 0;
  std::uint64_t commands_dropped = 0;  ///< Commands posted while the device loop was not running.
};

/// Runs both loops. @throws std::invalid_argument when seconds or block_seconds is not > 0.
LoopTimingResult MeasureLoopTiming(const LoopTimingOptions& options);

}  // namespace hsc::device
