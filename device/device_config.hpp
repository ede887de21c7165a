#pragma once

// Every parameter of the device loop (ARCHITECTURE §4): admittance, cart kinematics, the hardware's
// own limits, the investigators' limits, watchdog leases, re-homing. Validated once, before
// the loop is built; the loop itself never refuses a configuration at run time.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/device/messages.hpp"

namespace hsc::device {

/// Real time: free-running on the steady clock. Lockstep: each FilterCommand says how many
/// ticks to run; deadlines and the watchdog run on simulated time, plus a wall-clock lease.
enum class ClockMode : std::uint8_t { kRealTime = 0, kLockstep = 1 };

/// What the NACT-3D itself can do. Arm frame: x lateral (the cart axis, + to the
/// participant's right), y forward (away from the chest), z up; the origin is the start
/// position of the handle.
struct HardwareLimits {
  std::array<double, 3> shoulder_m{0.0, -0.3, 0.0};  ///< Shoulder centre in the arm frame.
  double workspace_radius_m = 0.6;  ///< Reach about the shoulder (front half plane only).
  double max_force_n = 4700.0;      ///< Peak push-pull force of the device.
  double sensor_range_n = 5000.0;   ///< Force-sensor readings beyond this are sensor faults.
  double max_speed_mps = 2.0;       ///< Fastest the drives may be commanded.
  double max_inertia_kg = 50.0;     ///< Largest operator-set virtual inertia.
  double max_arm_mass_kg = 20.0;    ///< Largest arm + end-effector mass the model accepts.
};

struct DeviceConfig {
  ClockMode clock_mode = ClockMode::kRealTime;
  double period_s = 0.001;  ///< 1 kHz.

  // Admittance on the cart axis: M v̇ = f − D v, M = arm_mass_kg + inertia_kg.
  double arm_mass_kg = 2.0;   ///< Participant's arm and the end effector.
  double inertia_kg = 3.0;    ///< Operator-set virtual inertia (DeviceControl kSetInertia).
  double damping_nspm = 2.0;  ///< D (N·s/m), ≥ 0.
  double spring_stiffness_npm = 20000.0;  ///< Virtual springs holding y and z at the start.
  double spring_damping_nspm = 400.0;
  double position_gain_per_s = 10.0;  ///< Velocity command = v_model + gain · (p_model − p_meas).

  // Cart kinematics: x_c = k_cart · p; the task's u_sat limits u_user.
  double k_cart = 10.0;
  core::CartPendulumParams task;  ///< u_sat and, for participant models, the task they see.

  HardwareLimits hardware;
  WorkspaceLimits limits;  ///< The investigators' limits (DeviceControl kSetWorkspace).

  // Watchdog (ARCHITECTURE §4): leases on device time and, in lockstep, on the wall clock.
  double watchdog_lease_s = 0.1;
  double lockstep_wall_lease_s = 2.0;
  double hold_decel_mps2 = 2.0;  ///< Velocity ramp to zero in safe hold and when disabled.
  double measured_position_tolerance_m = 0.02;  ///< Beyond the workspace by this: fault.

  // Re-homing.
  std::array<double, 3> start_position_m{0.0, 0.0, 0.0};
  double rehome_speed_mps = 0.1;
  double rehome_accel_mps2 = 0.5;
  double rehome_tolerance_m = 0.002;

  int zero_sensor_ticks = 100;  ///< Force samples averaged by kZeroSensor.

  // Queue sizes (powers of two).
  int sample_ring_capacity = 1024;
  int command_ring_capacity = 64;
};

/// Why limits would be refused against the hardware, or nullopt when they are acceptable.
std::optional<std::string> CheckWorkspaceLimits(const HardwareLimits& hardware,
                                                const std::array<double, 3>& start_position_m,
                                                const WorkspaceLimits& limits);

/// Why an inertia would be refused, or nullopt.
std::optional<std::string> CheckInertia(const HardwareLimits& hardware, double inertia_kg);

/// Why an arm mass would be refused (not finite, not above what keeps the y/z springs stable,
/// above hardware.max_arm_mass_kg), or nullopt.
std::optional<std::string> CheckArmMass(const DeviceConfig& config, double arm_mass_kg);

/// Why the participant's shoulder centre and the investigators' limits would be refused as a
/// pair: the shoulder not finite or the start position outside the workspace it implies, or the
/// limits refused against that workspace (CheckWorkspaceLimits); or nullopt. The one check of
/// every workspace control: the shoulder with the limits in force, the limits with the shoulder
/// in force, or both at once (kSetWorkspace, what a session's set-up sends).
std::optional<std::string> CheckWorkspace(const DeviceConfig& config,
                                          const std::array<double, 3>& shoulder_m,
                                          const WorkspaceLimits& limits);

/// @throws std::invalid_argument naming the first bad parameter, its value and what was expected.
void ValidateDeviceConfig(const DeviceConfig& config);

}  // namespace hsc::device
