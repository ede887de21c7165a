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

namespace hsc::device {

/// What the app asks of the device in every FilterCommand.
enum class FilterMode : std::uint8_t { kIdle = 0, kTrial = 1, kRehome = 2 };

/// The device's own operating mode.
enum class DeviceMode : std::uint8_t {
  kDisabled = 0,  ///< Starts here; only an explicit Enable leaves it.
  kEnabled = 1,   ///< Admittance running; FilterCommands are obeyed.
  kSafeHold = 2,  ///< Velocity ramped to zero, forces ignored; latched until Reset.
};

/// Latched and momentary fault bits (DeviceSample::faults, DeviceStatus::latched_faults).
enum FaultBit : std::uint32_t {
  kFaultNone = 0,
  kFaultWatchdog = 1u << 0,          ///< No valid command within the lease.
  kFaultEStop = 1u << 1,             ///< Emergency stop commanded.
  kFaultWorkspace = 1u << 2,         ///< Handle at a workspace limit (momentary).
  kFaultVelocity = 1u << 3,          ///< Velocity limit reached (momentary).
  kFaultForceClamp = 1u << 4,        ///< Force clamped (momentary).
  kFaultSensor = 1u << 5,            ///< NaN/Inf/out-of-range force sample ignored (momentary).
  kFaultOverrun = 1u << 6,           ///< Loop period overran (momentary).
  kFaultLockstepDeadline = 1u << 7,  ///< Lockstep: no step request within the wall-clock lease.
  kFaultShutdown = 1u << 8,          ///< The device process is stopping (SIGTERM/SIGINT).
};

/// One 1 kHz device sample.
struct DeviceSample {
  std::int64_t tick = 0;            ///< Device tick index since the device started.
  double time_s = 0.0;              ///< Device time of this tick (simulated in lockstep).
  double p_m = 0.0;                 ///< Admittance model position on the cart axis.
  double v_mps = 0.0;               ///< Admittance model velocity.
  double a_mps2 = 0.0;              ///< Admittance model acceleration.
  double measured_p_m = 0.0;        ///< Measured arm position on the cart axis (QC).
  std::array<double, 3> force_n{};  ///< Handle force x, y, z as used (after checks and clamp).
  double cart_pos_m = 0.0;          ///< x_c = k_cart · p.
  double cart_vel_mps = 0.0;        ///< ẋ_c = k_cart · v.
  double cart_acc_mps2 = 0.0;       ///< u = k_cart · a (the acceleration the task integrates).
  double u_user_mps2 = 0.0;         ///< k_cart · (f_x − D v) / M, limited to ±u_sat.
  /// The force moved the model in this tick: a trial tick the filter accepted (false in idle,
  /// which holds the arm, in re-home, disabled and safe hold).
  bool accepted = true;
  DeviceMode mode = DeviceMode::kDisabled;
  FilterMode filter_mode = FilterMode::kIdle;
  bool rehome_done = false;           ///< Re-homing reached the start position.
  std::uint32_t faults = kFaultNone;  ///< Fault bits active at this tick.
  /// The FilterCommand in force at this tick (its seq; 0 before the first): when a decision
  /// reached the handle.
  std::uint64_t command_seq = 0;
};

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
  WorkspaceLimits limits;                    ///< kSetLimits.
  double arm_mass_kg = 0.0;                  ///< kSetArmMass.
  std::array<double, 3> shoulder_m{};        ///< kSetShoulder: shoulder centre in the arm frame.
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
  // Force-sensor zeroing: completed zeroings since start, whether one is running, and the
  // offset (N, x y z) the latest one measured and now subtracts.
  std::uint64_t zero_count = 0;
  bool zeroing = false;
  std::array<double, 3> force_offset_n{};
};

}  // namespace hsc::device
