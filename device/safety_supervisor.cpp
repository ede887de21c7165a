#include "hsc/device/safety_supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace hsc::device {

std::uint32_t SafetySupervisor::FilterForce(const Vec3& raw_n, const Vec3& offset_n,
                                            Vec3* used_n) const {
  for (const double f : raw_n) {
    if (!std::isfinite(f) || std::abs(f) > hardware_.sensor_range_n) {
      *used_n = {0.0, 0.0, 0.0};
      return kFaultSensor;
    }
  }
  Vec3 f{raw_n[0] - offset_n[0], raw_n[1] - offset_n[1], raw_n[2] - offset_n[2]};
  const double norm = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  const double limit = std::min(limits_.max_force_n, hardware_.max_force_n);
  std::uint32_t faults = kFaultNone;
  if (norm > limit) {
    const double scale = limit / norm;
    for (double& component : f) component *= scale;
    faults |= kFaultForceClamp;
  }
  *used_n = f;
  return faults;
}

std::uint32_t SafetySupervisor::Constrain(Vec3* position_m, Vec3* velocity_mps) const {
  Vec3& p = *position_m;
  Vec3& v = *velocity_mps;
  std::uint32_t faults = kFaultNone;
  // Investigators' walls on the cart axis.
  if (p[0] < limits_.x_min_m) {
    p[0] = limits_.x_min_m;
    v[0] = std::max(v[0], 0.0);
    faults |= kFaultWorkspace;
  } else if (p[0] > limits_.x_max_m) {
    p[0] = limits_.x_max_m;
    v[0] = std::min(v[0], 0.0);
    faults |= kFaultWorkspace;
  }
  // Front half plane: never behind the shoulder.
  const Vec3& s = hardware_.shoulder_m;
  if (p[1] < s[1]) {
    p[1] = s[1];
    v[1] = std::max(v[1], 0.0);
    faults |= kFaultWorkspace;
  }
  // The reach about the shoulder.
  Vec3 r{p[0] - s[0], p[1] - s[1], p[2] - s[2]};
  const double radius = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (radius > hardware_.workspace_radius_m) {
    const double scale = hardware_.workspace_radius_m / radius;
    double outward = 0.0;
    for (int i = 0; i < 3; ++i) {
      r[i] *= scale;
      p[i] = s[i] + r[i];
      outward += v[i] * r[i];
    }
    outward /= hardware_.workspace_radius_m;
    if (outward > 0.0) {
      for (int i = 0; i < 3; ++i) v[i] -= outward * r[i] / hardware_.workspace_radius_m;
    }
    faults |= kFaultWorkspace;
  }
  // Speed limit (the investigators' is never above the hardware's).
  const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const double max_speed = std::min(limits_.max_speed_mps, hardware_.max_speed_mps);
  if (speed > max_speed) {
    const double scale = max_speed / speed;
    for (double& component : v) component *= scale;
    faults |= kFaultVelocity;
  }
  return faults;
}

bool SafetySupervisor::MeasuredInside(const Vec3& p, double tolerance_m) const {
  const Vec3& s = hardware_.shoulder_m;
  const double dx = p[0] - s[0];
  const double dy = p[1] - s[1];
  const double dz = p[2] - s[2];
  const double reach = hardware_.workspace_radius_m + tolerance_m;
  return std::isfinite(dx + dy + dz) && p[0] >= limits_.x_min_m - tolerance_m &&
         p[0] <= limits_.x_max_m + tolerance_m && dy >= -tolerance_m &&
         dx * dx + dy * dy + dz * dz <= reach * reach;
}

}  // namespace hsc::device
