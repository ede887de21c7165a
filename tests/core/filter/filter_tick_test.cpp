#include "hsc/app/session/task_integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace hsc::app {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTick = 1e-3;

std::vector<device::DeviceSample> Batch(int n, double cart_acc, double first_pos) {
  std::vector<device::DeviceSample> batch(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    batch[static_cast<std::size_t>(i)].cart_acc_mps2 = cart_acc;
    batch[static_cast<std::size_t>(i)].cart_pos_m = first_pos + 0.01 * i;
    batch[static_cast<std::size_t>(i)].cart_vel_mps = 0.5 + i;
  }
  return batch;
}

TEST(TaskIntegrator, SmallSwingAboutHangingDownMatchesTheDampedOscillatorClosedForm) {
  const core::CartPendulumParams params;
  TaskIntegrator integrator(params, kTick);
  const double phi0 = 1e-3;
  integrator.Reset(core::State(kPi + phi0, 0.0, 0.0, 0.0));
  // Linearised about θ = π: φ̈ = −(g/l) φ − c φ̇ with c = b/(m l²).
  const double w0 = std::sqrt(params.gravity_mps2 / params.length_m);
  const double c = params.damping / (params.mass_kg * params.length_m * params.length_m);
  const double zeta = c / (2.0 * w0);
  const double wd = w0 * std::sqrt(1.0 - zeta * zeta);
  const std::vector<device::DeviceSample> batch = Batch(17, 0.0, 0.0);
  double t = 0.0;
  for (int period = 0; period < 120; ++period) {
    integrator.Advance(batch);
    t += 17 * kTick;
    const double phi =
        phi0 * std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta * w0 / wd * std::sin(wd * t));
    const double got = core::WrapAngle(integrator.state()[core::kTheta] - kPi);
    ASSERT_NEAR(got, phi, 2e-7) << "at t = " << t;
  }
}

TEST(TaskIntegrator, TakesTheCartColumnsFromTheNewestDeviceSample) {
  TaskIntegrator integrator(core::CartPendulumParams{}, kTick);
  integrator.Reset(core::State(kPi, 0.0, 9.0, 9.0));
  const std::vector<device::DeviceSample> batch = Batch(16, 2.0, 0.25);
  const core::State& x = integrator.Advance(batch);
  EXPECT_DOUBLE_EQ(x[core::kCartPos], 0.25 + 0.01 * 15);
  EXPECT_DOUBLE_EQ(x[core::kCartVel], 0.5 + 15);
}

TEST(TaskIntegrator, RightwardCartAccelerationTipsTheUprightPendulumLeftInThePicture) {
  const core::CartPendulumParams params;
  TaskIntegrator integrator(params, kTick);
  integrator.Reset(core::State::Zero());
  integrator.Advance(Batch(50, 5.0, 0.0));
  EXPECT_LT(core::BobOffsetX(params, integrator.state()[core::kTheta]), 0.0);
}

TEST(TaskIntegrator, OneBatchOfSeventeenEqualsSeventeenBatchesOfOne) {
  const core::CartPendulumParams params;
  TaskIntegrator whole(params, kTick);
  TaskIntegrator split(params, kTick);
  whole.Reset(core::State(2.0, 1.0, 0.0, 0.0));
  split.Reset(core::State(2.0, 1.0, 0.0, 0.0));
  std::vector<device::DeviceSample> batch = Batch(17, 0.0, 0.0);
  for (int i = 0; i < 17; ++i) batch[static_cast<std::size_t>(i)].cart_acc_mps2 = 0.7 * i - 3.0;
  whole.Advance(batch);
  for (const device::DeviceSample& sample : batch) split.Advance({&sample, 1});
  EXPECT_EQ(whole.state(), split.state());
}

}  // namespace
}  // namespace hsc::app
