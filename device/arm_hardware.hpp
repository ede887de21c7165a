#pragma once

// The robot as the device loop sees it (ARCHITECTURE §4, ros2_control's read/write split): read the
// handle force and the arm position, command a velocity. SimulatedArm implements it for tests,
// lockstep studies and dry runs; a NACT-3D driver implements the same interface (device/README.md).

#include <array>

namespace hsc::device {

/// A 3-vector in the arm frame (x lateral = cart axis, y forward, z up).
using Vec3 = std::array<double, 3>;

/// One reading of the hardware at the start of a tick.
struct ArmReading {
  Vec3 force_n{};     ///< Handle force from the force-torque sensor (raw: may be NaN/Inf).
  Vec3 position_m{};  ///< Measured end-effector position.
};

class ArmHardware {
 public:
  virtual ~ArmHardware() = default;
  /// Reads force and position for the tick starting now. Real-time safe: no allocation,
  /// locks, blocking I/O or exceptions.
  virtual void Read(ArmReading* reading) = 0;
  /// Commands the end-effector velocity until the next tick. Real-time safe.
  virtual void CommandVelocity(const Vec3& velocity_mps) = 0;
};

}  // namespace hsc::device
