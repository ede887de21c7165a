#pragma once

// One 1 kHz device sample, the record every folder shares (ARCHITECTURE §5): the device loop
// produces it, the device link carries it, the filter period integrates it and storage keeps it
// (storage/record_fields.hpp, kDeviceSampleFields, says which members are stored and how). With
// the modes and fault bits it carries. Plain, fixed-size and trivially copyable: it crosses
// threads through single-writer buffers without allocating.

#include <array>
#include <cstdint>
#include <type_traits>

namespace hsc::core {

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
static_assert(std::is_trivially_copyable_v<DeviceSample>, "samples cross threads by copy");

}  // namespace hsc::core
