#include "hsc/device/device_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace hsc::device {
namespace {

std::string Refusal(const DeviceConfig& config) {
  try {
    ValidateDeviceConfig(config);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(DeviceConfig, DefaultsAreValid) {
  EXPECT_EQ(Refusal(DeviceConfig{}), "");
}

TEST(DeviceConfig, NegativeInertiaIsRefusedNamingTheValue) {
  DeviceConfig config;
  config.inertia_kg = -2.0;
  const std::string why = Refusal(config);
  EXPECT_NE(why.find("inertia_kg=-2"), std::string::npos) << why;
  EXPECT_NE(why.find("expected"), std::string::npos) << why;
}

TEST(DeviceConfig, BadParametersAreRefusedOneByOne) {
  const auto refused = [](auto change) {
    DeviceConfig config;
    change(config);
    return !Refusal(config).empty();
  };
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.period_s = 0.0; }));
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.arm_mass_kg = 0.0; }));
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.damping_nspm = -1.0; }));
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.spring_stiffness_npm = 1e9; }));  // unstable
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.k_cart = std::nan(""); }));
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.watchdog_lease_s = 0.0; }));
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.rehome_speed_mps = 5.0; }));
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.sample_ring_capacity = 1000; }));
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.start_position_m = {0.0, -0.5, 0.0}; }));
  EXPECT_TRUE(refused([](DeviceConfig& c) { c.limits.max_force_n = 4701.0; }));
}

TEST(CheckWorkspaceLimits, TheReachAboutTheShoulderBoundsTheCartAxis) {
  // Shoulder 0.3 m behind the start, reach 0.6 m: |x| ≤ sqrt(0.6² − 0.3²) ≈ 0.5196 m.
  const HardwareLimits hardware;
  const double x_reach = std::sqrt(0.36 - 0.09);
  WorkspaceLimits limits;
  limits.x_min_m = -(x_reach - 1e-3);
  limits.x_max_m = x_reach - 1e-3;
  EXPECT_FALSE(CheckWorkspaceLimits(hardware, {0.0, 0.0, 0.0}, limits).has_value());
  limits.x_max_m = x_reach + 1e-3;
  const auto why = CheckWorkspaceLimits(hardware, {0.0, 0.0, 0.0}, limits);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("reach about the shoulder"), std::string::npos) << *why;
  limits = WorkspaceLimits{};
  limits.x_min_m = 0.2;
  limits.x_max_m = 0.1;
  EXPECT_TRUE(CheckWorkspaceLimits(hardware, {0.0, 0.0, 0.0}, limits).has_value());
  limits = WorkspaceLimits{};
  limits.max_speed_mps = 0.0;
  EXPECT_TRUE(CheckWorkspaceLimits(hardware, {0.0, 0.0, 0.0}, limits).has_value());
}

TEST(CheckInertia, AcceptsTheHardwareRangeOnly) {
  const HardwareLimits hardware;
  EXPECT_FALSE(CheckInertia(hardware, 0.0).has_value());
  EXPECT_FALSE(CheckInertia(hardware, hardware.max_inertia_kg).has_value());
  EXPECT_TRUE(CheckInertia(hardware, -0.1).has_value());
  EXPECT_TRUE(CheckInertia(hardware, std::nan("")).has_value());
  EXPECT_TRUE(CheckInertia(hardware, hardware.max_inertia_kg + 1.0).has_value());
}

}  // namespace
}  // namespace hsc::device
