#pragma once

// The geometric and force limits of the device (ARCHITECTURE §4): the hardware workspace (a ball of
// ≈ 0.6 m about the shoulder, front half plane) intersected with the investigators' cart-axis
// walls, the velocity limit, the force-sensor validity check and the force clamp. The latched
// faults (watchdog, e-stop) are the loop's; this class only reports momentary fault bits.
// Real-time safe.

#include <cstdint>

#include "hsc/device/arm_hardware.hpp"
#include "hsc/device/device_config.hpp"
#include "hsc/device/messages.hpp"

namespace hsc::device {

class SafetySupervisor {
 public:
  /// Limits must have passed CheckWorkspaceLimits (programmer error otherwise: not checked).
  SafetySupervisor(const HardwareLimits& hardware, const WorkspaceLimits& limits)
      : hardware_(hardware), limits_(limits) {}

  void SetLimits(const WorkspaceLimits& limits) { limits_ = limits; }
  /// The shoulder must have passed CheckWorkspace.
  void SetShoulder(const Vec3& shoulder_m) { hardware_.shoulder_m = shoulder_m; }
  const WorkspaceLimits& limits() const { return limits_; }
  const HardwareLimits& hardware() const { return hardware_; }

  /// Force after the checks: a NaN/Inf component or one beyond the sensor range is a sensor
  /// fault (the whole sample is ignored: *used = 0, kFaultSensor); otherwise raw − offset with
  /// its magnitude clamped to limits.max_force_n (kFaultForceClamp when clamped).
  std::uint32_t FilterForce(const Vec3& raw_n, const Vec3& offset_n, Vec3* used_n) const;

  /// Puts a model state back inside the workspace: cart-axis walls, the ball about the
  /// shoulder and the front half plane (the outward velocity is removed: inelastic walls),
  /// then the speed limit. Returns kFaultWorkspace / kFaultVelocity for what it corrected.
  std::uint32_t Constrain(Vec3* position_m, Vec3* velocity_mps) const;

  /// Is a measured position inside the hardware workspace and the walls, within tolerance_m?
  bool MeasuredInside(const Vec3& position_m, double tolerance_m) const;

 private:
  HardwareLimits hardware_;
  WorkspaceLimits limits_;
};

}  // namespace hsc::device
