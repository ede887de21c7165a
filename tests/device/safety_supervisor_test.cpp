#include "hsc/device/safety_supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hsc::device {
namespace {

double Distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

TEST(SafetySupervisor, InvalidForceIsASensorFaultAndZeroed) {
  const SafetySupervisor supervisor(HardwareLimits{}, WorkspaceLimits{});
  for (const Vec3& raw : {Vec3{std::nan(""), 0, 0}, Vec3{0, HUGE_VAL, 0}, Vec3{0, 0, -5001.0}}) {
    Vec3 used{1, 1, 1};
    EXPECT_EQ(supervisor.FilterForce(raw, {}, &used), kFaultSensor);
    EXPECT_EQ(used, (Vec3{0, 0, 0}));
  }
}

TEST(SafetySupervisor, ForceIsOffsetThenClampedKeepingItsDirection) {
  WorkspaceLimits limits;
  limits.max_force_n = 50.0;
  const SafetySupervisor supervisor(HardwareLimits{}, limits);
  Vec3 used{};
  EXPECT_EQ(supervisor.FilterForce({11.0, 2.0, 3.0}, {1.0, 2.0, 3.0}, &used), kFaultNone);
  EXPECT_EQ(used, (Vec3{10.0, 0.0, 0.0}));
  EXPECT_EQ(supervisor.FilterForce({300.0, 400.0, 0.0}, {}, &used), kFaultForceClamp);
  EXPECT_NEAR(used[0], 30.0, 1e-12);
  EXPECT_NEAR(used[1], 40.0, 1e-12);
}

TEST(SafetySupervisor, WallsStopOutwardMotionOnly) {
  const SafetySupervisor supervisor(HardwareLimits{}, WorkspaceLimits{});
  Vec3 p{0.6, 0.0, 0.0};
  Vec3 v{0.5, 0.0, 0.0};
  EXPECT_NE(supervisor.Constrain(&p, &v) & kFaultWorkspace, 0u);
  EXPECT_EQ(p[0], 0.5);
  EXPECT_EQ(v[0], 0.0);
  p = {0.6, 0.0, 0.0};
  v = {-0.2, 0.0, 0.0};  // already coming back
  supervisor.Constrain(&p, &v);
  EXPECT_EQ(v[0], -0.2);
}

TEST(SafetySupervisor, ThePointIsProjectedOntoTheReachAboutTheShoulder) {
  const HardwareLimits hardware;
  const SafetySupervisor supervisor(hardware, WorkspaceLimits{});
  Vec3 p{0.0, 0.5, 0.2};  // 0.8 m forward of the shoulder, 0.2 up: beyond the reach
  Vec3 v{0.0, 0.3, 0.0};
  EXPECT_NE(supervisor.Constrain(&p, &v) & kFaultWorkspace, 0u);
  EXPECT_NEAR(Distance(p, hardware.shoulder_m), hardware.workspace_radius_m, 1e-12);
  // Only the radial part of the velocity is removed: what is left is tangential.
  const Vec3 r{p[0] - hardware.shoulder_m[0], p[1] - hardware.shoulder_m[1],
               p[2] - hardware.shoulder_m[2]};
  EXPECT_NEAR(v[0] * r[0] + v[1] * r[1] + v[2] * r[2], 0.0, 1e-12);
  EXPECT_GT(std::abs(v[2]), 0.0);
}

TEST(SafetySupervisor, NeverBehindTheShoulder) {
  const HardwareLimits hardware;
  const SafetySupervisor supervisor(hardware, WorkspaceLimits{});
  Vec3 p{0.0, -0.4, 0.0};
  Vec3 v{0.0, -0.1, 0.0};
  supervisor.Constrain(&p, &v);
  EXPECT_GE(p[1], hardware.shoulder_m[1]);
  EXPECT_GE(v[1], 0.0);
}

TEST(SafetySupervisor, SpeedIsLimited) {
  WorkspaceLimits limits;
  limits.max_speed_mps = 0.5;
  const SafetySupervisor supervisor(HardwareLimits{}, limits);
  Vec3 p{};
  Vec3 v{0.6, 0.0, 0.8};
  EXPECT_EQ(supervisor.Constrain(&p, &v), kFaultVelocity);
  EXPECT_NEAR(std::hypot(v[0], v[1], v[2]), 0.5, 1e-12);
  EXPECT_NEAR(v[0] / v[2], 0.75, 1e-12);
}

TEST(SafetySupervisor, MeasuredPositionCheckHasATolerance) {
  const SafetySupervisor supervisor(HardwareLimits{}, WorkspaceLimits{});
  EXPECT_TRUE(supervisor.MeasuredInside({0.51, 0.0, 0.0}, 0.02));
  EXPECT_FALSE(supervisor.MeasuredInside({0.53, 0.0, 0.0}, 0.02));
  EXPECT_FALSE(supervisor.MeasuredInside({0.0, 0.0, std::nan("")}, 0.02));
}

}  // namespace
}  // namespace hsc::device
