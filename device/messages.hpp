#pragma once

// The plain messages exchanged between the app and the device (ARCHITECTURE §4, the DDS table).
// These are what the device loop consumes and produces and what the app-side DeviceLink
// exposes; the DDS layer (device/dds) converts them to and from the IDL-generated types, which
// never leave device/. Fixed-size and trivially copyable, so they cross thread boundaries
// through single-writer buffers without allocating.

#include <array>
#include <cstdint>

#include "hsc/core/filter/hybrid_filter.hpp"
#include "hsc/core/model/task_state.hpp"
#include "hsc/core/records/device_sample.hpp"

namespace hsc::device {

// The 1 kHz sample, with the modes and fault bits it carries, is core's record
// (core/records/device_sample.hpp), the one storage keeps too; the device names it as its own.
using core::DeviceMode;
using core::DeviceSample;
using core::FaultBit;
using core::FilterMode;
using enum core::FaultBit;  // kFaultNone, kFaultWatchdog, ...

/// Enough for one filter period at 60 Hz (16 or 17 ticks) with a wide margin.
inline constexpr int kMaxSamplesPerBatch = 64;

/// DeviceSamples: the batch of ticks run since the previous batch (in lockstep: the reply to
/// the FilterCommand with the same sequence number).
struct DeviceSampleBatch {
  std::uint64_t seq = 0;
  std::uint64_t incarnation_id = 0;
  std::uint32_t count = 0;
  std::array<DeviceSample, kMaxSamplesPerBatch> samples{};
};

/// FilterCommand: sent by the app every filter period while the device is enabled.
struct FilterCommand {
  std::uint64_t seq = 0;  ///< Strictly increasing; stale or repeated ones are ignored.
  FilterMode mode = FilterMode::kIdle;
  std::uint64_t trial_id = 0;
  /// The hybrid filter's decision for this period and the input it applies (m/s², cart axis):
  /// accept and saturate let the force drive the admittance model within ±u_sat, reject holds
  /// the velocity, replace accelerates the cart at u_applied. Ignored outside trials.
  core::FilterAction action = core::FilterAction::kAccept;
  double u_applied_mps2 = 0.0;
  std::uint32_t ticks_to_advance = 0;  ///< Lockstep only: device ticks to run (0 in real time).
  core::TaskState task_state;          ///< Lockstep: the state the participant sees.
};

/// DeviceControl command kinds. kSetParticipantModel exists only on simulated devices.
enum class ControlKind : std::uint8_t {
  kEnable = 0,
  kDisable = 1,
  kSetInertia = 2,
  kSetLimits = 3,
  kZeroSensor = 4,
  kEStop = 5,
  kReset = 6,
  kSetParticipantModel = 7,
  kSetArmMass = 8,   ///< The participant's arm and end-effector mass in the admittance model.
  kSetShoulder = 9,  ///< The participant's shoulder centre (arm frame), measured per session.
  /// The shoulder centre and the investigators' limits at once, checked as one pair: a session's
  /// set-up sends this, since either alone is checked against the other one in force.
  kSetWorkspace = 10,
};

/// Workspace limits on the cart axis set by the investigators (tighter than the hardware's).
struct WorkspaceLimits {
  double x_min_m = -0.5;
  double x_max_m = 0.5;
  double max_speed_mps = 1.0;
  double max_force_n = 60.0;
};

/// DeviceControl: events from the app; acknowledged by command id in DeviceStatus.
struct DeviceControl {
  std::uint64_t command_id = 0;
  ControlKind kind = ControlKind::kDisable;
  double inertia_kg = 0.0;                   ///< kSetInertia: operator-set virtual inertia.
  WorkspaceLimits limits;                    ///< kSetLimits, kSetWorkspace.
  double arm_mass_kg = 0.0;                  ///< kSetArmMass.
  std::array<double, 3> shoulder_m{};        ///< kSetShoulder, kSetWorkspace (arm frame).
  std::array<char, 256> participant_spec{};  ///< kSetParticipantModel: "synthetic:skill=…,seed=…".
};

/// DeviceStatus: 10 Hz and on change.
struct DeviceStatus {
  std::uint64_t incarnation_id = 0;
  DeviceMode mode = DeviceMode::kDisabled;
  std::uint32_t latched_faults = kFaultNone;
  std::uint64_t last_acked_command_id = 0;
  bool last_command_ok = true;
  std::array<char, 160> last_command_reason{};  ///< Why the last command was refused ("" if ok).
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;
  double period_error_p50_s = 0.0;
  double period_error_p99_s = 0.0;
  double period_error_max_s = 0.0;
  bool sched_fifo_granted = false;
  bool mlockall_granted = false;
  std::uint64_t commands_ignored = 0;    ///< Stale, duplicated or out-of-order FilterCommands.
  std::uint64_t sensor_faults = 0;       ///< Force samples rejected as invalid.
  std::array<char, 160> fault_reason{};  ///< Why the latest latched fault was raised ("" if none).
  std::uint64_t samples_dropped = 0;     ///< Samples lost because nobody collected them in time.
  // The admittance and workspace settings in force (what the set-up controls left).
  double arm_mass_kg = 0.0;
  double inertia_kg = 0.0;
  std::array<double, 3> shoulder_m{};
  WorkspaceLimits limits;
  // Force-sensor zeroing: completed zeroings since start, the ticks of the one running, and the
  // offset (N, x y z) the latest one measured and now subtracts.
  std::uint64_t zero_count = 0;
  std::uint32_t zero_ticks_left = 0;  ///< Ticks the running zeroing still averages (0 if none).
  std::array<double, 3> force_offset_n{};

  bool zeroing() const { return zero_ticks_left > 0; }
};

}  // namespace hsc::device
