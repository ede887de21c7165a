#include "hsc/device/device_config.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace hsc::device {

namespace {

bool IsPowerOfTwo(int n) {
  return n >= 2 && (n & (n - 1)) == 0;
}

/// Is the point inside the hardware workspace (the ball about the shoulder, front half)?
bool InsideWorkspace(const HardwareLimits& hardware, double x, double y, double z) {
  const double dx = x - hardware.shoulder_m[0];
  const double dy = y - hardware.shoulder_m[1];
  const double dz = z - hardware.shoulder_m[2];
  return dy >= 0.0 &&
         dx * dx + dy * dy + dz * dz <= hardware.workspace_radius_m * hardware.workspace_radius_m;
}

/// The cart-axis range inside the hardware workspace at the start position's y and z.
std::pair<double, double> ReachableX(const HardwareLimits& hardware,
                                     const std::array<double, 3>& start_position_m) {
  const double dy = start_position_m[1] - hardware.shoulder_m[1];
  const double dz = start_position_m[2] - hardware.shoulder_m[2];
  const double half = std::sqrt(
      std::max(0.0, hardware.workspace_radius_m * hardware.workspace_radius_m - dy * dy - dz * dz));
  return {hardware.shoulder_m[0] - half, hardware.shoulder_m[0] + half};
}

}  // namespace

std::optional<std::string> CheckWorkspaceLimits(const HardwareLimits& hardware,
                                                const std::array<double, 3>& start_position_m,
                                                const WorkspaceLimits& limits) {
  std::ostringstream why;
  if (!std::isfinite(limits.x_min_m) || !std::isfinite(limits.x_max_m) ||
      limits.x_min_m >= limits.x_max_m) {
    why << "workspace limits x_min_m=" << limits.x_min_m << ", x_max_m=" << limits.x_max_m
        << ": expected finite with x_min_m < x_max_m";
    return why.str();
  }
  if (limits.x_min_m > start_position_m[0] || limits.x_max_m < start_position_m[0]) {
    why << "workspace limits [" << limits.x_min_m << ", " << limits.x_max_m
        << "] m: expected to contain the start position x=" << start_position_m[0];
    return why.str();
  }
  for (const double x : {limits.x_min_m, limits.x_max_m}) {
    if (!InsideWorkspace(hardware, x, start_position_m[1], start_position_m[2])) {
      const auto [low, high] = ReachableX(hardware, start_position_m);
      why << std::setprecision(3) << "workspace limit x=" << x << " m: outside the "
          << hardware.workspace_radius_m << " m reach about the shoulder: expected x in [" << low
          << ", " << high << "] m";
      return why.str();
    }
  }
  if (!(limits.max_speed_mps > 0.0 && limits.max_speed_mps <= hardware.max_speed_mps)) {
    why << "max_speed_mps=" << limits.max_speed_mps << ": expected in (0, "
        << hardware.max_speed_mps << "]";
    return why.str();
  }
  if (!(limits.max_force_n > 0.0 && limits.max_force_n <= hardware.max_force_n)) {
    why << "max_force_n=" << limits.max_force_n << ": expected in (0, " << hardware.max_force_n
        << "]";
    return why.str();
  }
  return std::nullopt;
}

std::optional<std::string> CheckInertia(const HardwareLimits& hardware, double inertia_kg) {
  if (inertia_kg >= 0.0 && inertia_kg <= hardware.max_inertia_kg) return std::nullopt;
  std::ostringstream why;
  why << "inertia_kg=" << inertia_kg << ": expected in [0, " << hardware.max_inertia_kg << "]";
  return why.str();
}

std::optional<std::string> CheckArmMass(const DeviceConfig& config, double arm_mass_kg) {
  // The y/z springs are integrated semi-implicitly: kept at sqrt(k / m) · dt < 0.5.
  const double min_kg = config.spring_stiffness_npm * std::pow(config.period_s / 0.5, 2.0);
  if (std::isfinite(arm_mass_kg) && arm_mass_kg > min_kg &&
      arm_mass_kg <= config.hardware.max_arm_mass_kg) {
    return std::nullopt;
  }
  std::ostringstream why;
  why << "arm_mass_kg=" << arm_mass_kg << ": expected in (" << min_kg << ", "
      << config.hardware.max_arm_mass_kg << "]";
  return why.str();
}

std::optional<std::string> CheckWorkspace(const DeviceConfig& config,
                                          const std::array<double, 3>& shoulder_m,
                                          const WorkspaceLimits& limits) {
  std::ostringstream why;
  why << std::setprecision(3) << "shoulder (" << shoulder_m[0] << ", " << shoulder_m[1] << ", "
      << shoulder_m[2] << ") m: ";
  HardwareLimits hardware = config.hardware;
  hardware.shoulder_m = shoulder_m;
  const auto& s = config.start_position_m;
  bool finite = true;
  for (const double c : shoulder_m) finite = finite && std::isfinite(c);
  if (!finite || !InsideWorkspace(hardware, s[0], s[1], s[2])) {
    why << "expected finite, y <= " << s[1] << " and within " << hardware.workspace_radius_m
        << " m of the start position";
    return why.str();
  }
  if (auto refused = CheckWorkspaceLimits(hardware, config.start_position_m, limits)) {
    why << *refused;
    return why.str();
  }
  return std::nullopt;
}

void ValidateDeviceConfig(const DeviceConfig& config) {
  auto require = [](bool ok, const char* name, double value, const char* expected) {
    if (ok) return;
    std::ostringstream why;
    why << "device config " << name << "=" << value << ": expected " << expected;
    throw std::invalid_argument(why.str());
  };
  require(config.period_s > 0.0 && config.period_s <= 0.01, "period_s", config.period_s,
          "in (0, 0.01]");
  require(config.arm_mass_kg > 0.0 && std::isfinite(config.arm_mass_kg), "arm_mass_kg",
          config.arm_mass_kg, "> 0");
  if (auto why = CheckInertia(config.hardware, config.inertia_kg)) {
    throw std::invalid_argument("device config " + *why);
  }
  require(config.hardware.max_arm_mass_kg > 0.0, "hardware.max_arm_mass_kg",
          config.hardware.max_arm_mass_kg, "> 0");
  require(config.arm_mass_kg <= config.hardware.max_arm_mass_kg, "arm_mass_kg", config.arm_mass_kg,
          "<= hardware.max_arm_mass_kg");
  require(config.damping_nspm >= 0.0 && std::isfinite(config.damping_nspm), "damping_nspm",
          config.damping_nspm, ">= 0");
  require(config.spring_stiffness_npm > 0.0 && std::isfinite(config.spring_stiffness_npm),
          "spring_stiffness_npm", config.spring_stiffness_npm, "> 0");
  require(config.spring_damping_nspm >= 0.0, "spring_damping_nspm", config.spring_damping_nspm,
          ">= 0");
  // The y/z springs are integrated semi-implicitly: stable while ω·dt < 2, kept well below.
  const double omega = std::sqrt(config.spring_stiffness_npm / config.arm_mass_kg);
  require(omega * config.period_s < 0.5, "spring_stiffness_npm", config.spring_stiffness_npm,
          "sqrt(k / arm_mass_kg) * period_s < 0.5 (stable spring integration)");
  require(config.position_gain_per_s >= 0.0 && config.position_gain_per_s * config.period_s < 1.0,
          "position_gain_per_s", config.position_gain_per_s, "in [0, 1 / period_s)");
  require(config.k_cart > 0.0 && std::isfinite(config.k_cart), "k_cart", config.k_cart, "> 0");
  require(config.task.u_sat_mps2 > 0.0, "task.u_sat_mps2", config.task.u_sat_mps2, "> 0");
  require(config.hardware.workspace_radius_m > 0.0, "hardware.workspace_radius_m",
          config.hardware.workspace_radius_m, "> 0");
  require(config.hardware.max_force_n > 0.0, "hardware.max_force_n", config.hardware.max_force_n,
          "> 0");
  require(config.hardware.sensor_range_n >= config.hardware.max_force_n, "hardware.sensor_range_n",
          config.hardware.sensor_range_n, ">= hardware.max_force_n");
  require(config.hardware.max_speed_mps > 0.0, "hardware.max_speed_mps",
          config.hardware.max_speed_mps, "> 0");
  if (auto why = CheckWorkspaceLimits(config.hardware, config.start_position_m, config.limits)) {
    throw std::invalid_argument("device config " + *why);
  }
  const auto& s = config.start_position_m;
  require(InsideWorkspace(config.hardware, s[0], s[1], s[2]), "start_position_m[0]", s[0],
          "a start position inside the hardware workspace");
  require(config.watchdog_lease_s >= config.period_s, "watchdog_lease_s", config.watchdog_lease_s,
          ">= period_s");
  require(config.lockstep_wall_lease_s > 0.0, "lockstep_wall_lease_s", config.lockstep_wall_lease_s,
          "> 0");
  require(config.hold_decel_mps2 > 0.0, "hold_decel_mps2", config.hold_decel_mps2, "> 0");
  require(config.measured_position_tolerance_m > 0.0, "measured_position_tolerance_m",
          config.measured_position_tolerance_m, "> 0");
  require(config.rehome_speed_mps > 0.0 && config.rehome_speed_mps <= config.limits.max_speed_mps,
          "rehome_speed_mps", config.rehome_speed_mps, "in (0, limits.max_speed_mps]");
  require(config.rehome_accel_mps2 > 0.0, "rehome_accel_mps2", config.rehome_accel_mps2, "> 0");
  require(config.rehome_tolerance_m > 0.0, "rehome_tolerance_m", config.rehome_tolerance_m, "> 0");
  require(config.zero_sensor_ticks >= 1, "zero_sensor_ticks", config.zero_sensor_ticks, ">= 1");
  require(IsPowerOfTwo(config.sample_ring_capacity) &&
              config.sample_ring_capacity >= kMaxSamplesPerBatch,
          "sample_ring_capacity", config.sample_ring_capacity,
          "a power of two >= kMaxSamplesPerBatch");
  require(IsPowerOfTwo(config.command_ring_capacity), "command_ring_capacity",
          config.command_ring_capacity, "a power of two >= 2");
}

}  // namespace hsc::device
