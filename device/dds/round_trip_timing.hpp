#pragma once

// The lockstep step round trip app -> device -> app next to a bare Fast DDS ping-pong of the
// same message sizes, measured in the same run (ARCHITECTURE §9: step p99 within 1.5× of bare), for
// `hsc check-timing` and the latency tools in tests/device/dds.
//
// The bare ping-pong uses the same generated types, the same QoS and the same participant
// factory and profile as the device and its link, with no device loop and no hand-off between
// threads on the echo side (it replies from the DDS listener). Run the echo in a process of
// its own, as the device is.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "hsc/device/dds/dds_profile.hpp"
#include "hsc/device/device_link.hpp"

namespace hsc::device {

/// Ticks per lockstep step in the measurement (the app's 60 Hz filter period at 1 kHz), so the
/// reply batch has this many samples.
constexpr int kTimedStepTicks = 17;

/// The echo side: answers every FilterCommand from its listener with a DeviceSamples batch of
/// `samples` samples and the command's sequence number. Lives until destroyed.
class BareEcho {
 public:
  /// @throws std::runtime_error / std::invalid_argument from the participant factory.
  BareEcho(const DdsProfile& profile, int domain, int samples);
  ~BareEcho();
  BareEcho(const BareEcho&) = delete;
  BareEcho& operator=(const BareEcho&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The ping side.
class BarePing {
 public:
  /// @throws std::runtime_error / std::invalid_argument from the participant factory.
  BarePing(const DdsProfile& profile, int domain);
  ~BarePing();
  BarePing(const BarePing&) = delete;
  BarePing& operator=(const BarePing&) = delete;

  /// Both endpoints have matched the echo's.
  bool Matched() const;
  /// Polls Matched() until it holds or `timeout` passes.
  bool WaitForMatch(std::chrono::milliseconds timeout) const;
  /// One round trip: a FilterCommand of kTimedStepTicks ticks with the next sequence number,
  /// then waits up to `timeout` for its reply. False when the reply did not come.
  bool RoundTrip(std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct RoundTripTimingOptions {
  int round_trips = 10000;                  ///< Measured round trips of each kind.
  int block = 500;                          ///< Round trips per alternating block.
  int warm_up = 200;                        ///< Unmeasured round trips of each kind first.
  std::chrono::milliseconds timeout{1000};  ///< A reply later than this counts as lost.
};

struct RoundTripTimingResult {
  std::vector<double> bare_us;  ///< Bare ping-pong round trips (µs), in order.
  std::vector<double> step_us;  ///< Lockstep step round trips (µs), in order.
  std::size_t bare_lost = 0;
  std::size_t step_lost = 0;  ///< Steps that failed or returned a batch of the wrong size.
};

/// Alternating blocks of bare round trips and lockstep Step() calls of kTimedStepTicks ticks,
/// until each has `round_trips` (so both see the same load on a shared machine). `link` must
/// talk to a lockstep device that is enabled; the task state sent is a slow swing near the
/// hanging position. Never hangs: every wait is bounded by options.timeout.
RoundTripTimingResult MeasureRoundTrips(BarePing& bare, DeviceLink& link,
                                        const RoundTripTimingOptions& options);

}  // namespace hsc::device
