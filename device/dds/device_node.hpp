#pragma once

// The DDS side of nact3d-device (ARCHITECTURE §4): the device's participant, its endpoints, and the
// host thread that moves messages between them and the device loop.
//  - Lockstep: the host thread waits on the FilterCommand reader, runs the loop for the
//    command's ticks (DeviceHost::Lockstep) and writes the reply batch with the same seq.
//  - Real time: the loop free-runs on its own thread; the host thread hands commands, task
//    states and controls to it through the loop's single-writer queues and publishes the
//    collected samples at every command (and at least every samples period).
// In both, DeviceStatus goes out at 10 Hz and whenever mode, faults or acknowledgement change.

#include <atomic>
#include <cstdint>
#include <memory>

#include "hsc/device/dds/dds_profile.hpp"
#include "hsc/device/device_host.hpp"

namespace hsc::device {

struct DeviceNodeOptions {
  int domain_id = 0;
  DdsProfile profile = DefaultDdsProfile();
  TopicTiming timing;
  double status_period_s = 0.1;        ///< DeviceStatus at least this often.
  double samples_period_s = 1.0 / 60;  ///< Real time: DeviceSamples at least this often.
};

/// What the node counted (beyond the loop's DeviceStatus).
struct DeviceNodeCounters {
  std::uint64_t commands_received = 0;
  std::uint64_t commands_malformed = 0;  ///< Refused by the wire conversion (also in status).
  std::uint64_t controls_received = 0;
  std::uint64_t batches_sent = 0;
  std::uint64_t statuses_sent = 0;
  std::uint64_t command_deadlines_missed = 0;  ///< FilterCommand deadline QoS events.
  std::uint64_t app_liveliness_lost = 0;       ///< The app's command writer stopped being alive.
  /// Participants DDS Security did not authorise (a site profile only): failed, left or still
  /// unauthenticated at the stop; each reported on stderr ("refused participant …"). Final once
  /// Run() returned: nothing is refused after it (the lines printed are this many).
  std::uint64_t participants_refused = 0;
};

class DeviceNode {
 public:
  /// Creates the participant through the participant factory and the endpoints.
  /// @throws std::runtime_error / std::invalid_argument from the factory.
  DeviceNode(const DeviceNodeOptions& options, DeviceHost& host);
  ~DeviceNode();
  DeviceNode(const DeviceNode&) = delete;
  DeviceNode& operator=(const DeviceNode&) = delete;

  /// Serves until `stop` is true (checked at least every 5 ms), then brings the device to a
  /// safe hold and publishes its last status, and reports the participants DDS Security never
  /// authenticated as refused. Starts the real-time loop thread if needed.
  void Run(const std::atomic<bool>& stop);

  DeviceNodeCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hsc::device
