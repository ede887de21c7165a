#pragma once

// The app's view of the device (ARCHITECTURE §2, §4): what the session runner uses to connect,
// control, step or feed the device, and to learn about its health. Plain structs only: no DDS
// type appears here. Two implementations drive the same device-loop code: DdsDeviceLink (a
// nact3d-device process over DDS) and InProcessDeviceLink (the loop in this process).
//
// Threads: one app thread calls a link at a time (the session runner); the link's own
// receiving threads (DDS) meet it through a mutex that the app side only ever try_locks in
// TakeSamples, and waits on (bounded) in the calls that are waits by nature (WaitForDevice,
// SendControl, Step).

#include <array>
#include <chrono>
#include <cstdint>

#include "hsc/core/model/task_state.hpp"
#include "hsc/device/human_input.hpp"
#include "hsc/device/messages.hpp"

namespace hsc::device {

/// How a link call ended.
enum class LinkResult : std::uint8_t {
  kOk = 0,
  kTimeout,       ///< No device, ack or reply within the bound given.
  kRefused,       ///< The device acknowledged the control and refused it (see the reason).
  kIgnored,       ///< The device ignored the FilterCommand (stale, duplicate, out of order).
  kDeviceLost,    ///< The device stopped being alive (liveliness) and has not come back.
  kNotConnected,  ///< No device has been seen yet (call WaitForDevice first).
  kWrongMode,     ///< A lockstep call on a real-time device or the reverse.
};

/// Text for a LinkResult ("ok", "timeout", …).
const char* Describe(LinkResult result);

/// The outcome of SendControl.
struct ControlAck {
  LinkResult result = LinkResult::kTimeout;
  std::uint64_t command_id = 0;    ///< The id the link gave the control.
  std::array<char, 160> reason{};  ///< The device's reason when refused.
};

/// What the link knows about the device and the connection, beyond DeviceStatus.
struct LinkHealth {
  bool connected = false;               ///< A device has been seen and is alive now.
  std::uint64_t incarnation_id = 0;     ///< Of the device now connected (0: none yet).
  std::uint64_t incarnations_seen = 0;  ///< 1 after the first device; +1 at every restart.
  std::uint64_t lost_count = 0;         ///< Times the device stopped being alive.
  std::uint64_t replies_late = 0;       ///< Lockstep replies that came after their step gave up.
  std::uint64_t replies_missing = 0;    ///< Lockstep steps that timed out.
  std::uint64_t replies_invalid = 0;    ///< Replies refused as malformed.
  std::uint64_t batches_dropped = 0;    ///< Real time: batches the app did not take in time.
  std::uint64_t commands_sent = 0;
  std::uint64_t commands_dropped = 0;  ///< Real time: the send queue was full (DDS link).
};

class DeviceLink {
 public:
  virtual ~DeviceLink() = default;

  /// Which clock mode the device runs in (fixed at start).
  virtual bool lockstep() const = 0;

  /// Waits (bounded) until a device is there and its first DeviceStatus has arrived.
  /// kOk, or kTimeout.
  virtual LinkResult WaitForDevice(std::chrono::milliseconds timeout) = 0;

  /// Sends `control` with a fresh command id (the one in `control` is replaced) and waits
  /// (bounded) for the DeviceStatus that acknowledges that id. kOk, kRefused (with the reason),
  /// kTimeout, kDeviceLost or kNotConnected.
  virtual ControlAck SendControl(const DeviceControl& control,
                                 std::chrono::milliseconds timeout) = 0;

  /// Lockstep: sends `command` (its seq is the caller's) and waits (bounded) for the
  /// DeviceSamples batch with the same seq: exactly command.ticks_to_advance samples. A reply
  /// for an earlier step that comes late is dropped and counted. kOk, kTimeout, kIgnored
  /// (in-process only; over DDS an ignored command shows as kTimeout), kDeviceLost,
  /// kNotConnected or kWrongMode.
  virtual LinkResult Step(const FilterCommand& command, DeviceSampleBatch* reply,
                          std::chrono::milliseconds timeout) = 0;

  /// Real time: sends `command` without waiting (the DDS link queues it for its sending
  /// thread). kOk, kDeviceLost, kNotConnected, kWrongMode. Never blocks or allocates.
  virtual LinkResult SendCommand(const FilterCommand& command) = 0;
  /// The task state the participant sees now (best effort; in lockstep it also travels in
  /// each FilterCommand). Never blocks; in real time never allocates.
  virtual void SendTaskState(const core::TaskState& state) = 0;
  /// The newest reading of the person's input device (a mouse or gamepad arm,
  /// device/human_input.hpp), from the one thread that reads it (the display loop). False when
  /// this link carries no input (the default). Never blocks; never allocates.
  virtual bool SendHandleInput(const HandleInput& /*input*/) { return false; }
  /// Real time: moves the samples received since the previous call into *batch (at most
  /// kMaxSamplesPerBatch; the rest stay for the next call); returns their count (0 when none
  /// or when a receiving thread holds the buffer at this instant). Never blocks.
  virtual std::uint32_t TakeSamples(DeviceSampleBatch* batch) = 0;

  /// The newest DeviceStatus: mode, latched faults and their reason, acknowledgements, loop
  /// statistics. All zero before the first one arrived. Never blocks or locks (the runner
  /// calls it every filter period); call it from one thread.
  virtual DeviceStatus Status() const = 0;
  /// Connection, restarts (new incarnation id) and losses (liveliness). Never blocks or locks;
  /// call it from one thread.
  virtual LinkHealth Health() const = 0;
};

}  // namespace hsc::device
