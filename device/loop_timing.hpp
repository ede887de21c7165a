#pragma once

// The device loop's real-time period error next to a bare clock_nanosleep 1 kHz loop measured
// in the same run (ARCHITECTURE §9: device p99 within 1.2× of the bare loop's), for
// `hsc check-timing` and the hsc_device_loop_timing tool. Both run on one thread with the same
// real-time setup, in short alternating blocks (bare, device, bare) so that load on the machine
// falls on both alike; the two bare halves compared with each other show how far the ratio
// moves by chance alone (on a shared VM, ±10–30 % in a 15-s run). The
// device loop runs as in nact3d-device: enabled, a simulated arm with a synthetic participant,
// and a host thread sending a FilterCommand and a TaskState every 1/60 s and collecting the
// samples.

#include <cstdint>

#include "hsc/device/messages.hpp"
#include "hsc/device/period_stats.hpp"
#include "hsc/device/real_time.hpp"

namespace hsc::device {

struct LoopTimingOptions {
  double seconds = 30.0;  ///< Of the device loop and of each bare half (the run takes 3×).
  /// Length of each alternating block. Short blocks (tens of ms) let both loops meet the
  /// same bursts of load on a shared machine; a 1-s block leaves the p99 ratio to chance.
  double block_seconds = 0.02;
  int priority = 80;  ///< SCHED_FIFO priority asked for the loop thread.
  /// After the run, munlockall() if mlockall was granted (for a caller that goes on with other
  /// work, e.g. check-timing); the tool keeps the lock.
  bool unlock_after = false;
};

struct LoopTimingResult {
  explicit LoopTimingResult(double period_s)
      : bare(period_s), bare_first(period_s), bare_second(period_s), device(period_s) {}
  PeriodStats bare;         ///< The bare clock_nanosleep loop: both halves.
  PeriodStats bare_first;   ///< The bare blocks before each device block.
  PeriodStats bare_second;  ///< The bare blocks after each device block.
  PeriodStats device;       ///< The device loop.
  RealTimeGrant grant;
  DeviceStatus status;  ///< The loop's status at the end.
  std::uint64_t samples_collected = 0;
  std::uint64_t commands_dropped = 0;  ///< Commands posted while the device loop was not running.
};

/// The device p99 over the pooled bare p99 (the budget's figure), and the second bare half's
/// p99 over the first's (the noise floor). A p99 in the first 2-µs bin counts as one bin.
double DeviceToBareP99Ratio(const LoopTimingResult& r);
double BareHalvesP99Ratio(const LoopTimingResult& r);

/// Runs both loops. @throws std::invalid_argument when seconds or block_seconds is not > 0.
LoopTimingResult MeasureLoopTiming(const LoopTimingOptions& options);

}  // namespace hsc::device
