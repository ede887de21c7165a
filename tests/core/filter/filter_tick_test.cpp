#include "hsc/core/filter/filter_tick.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "hsc/tests/support/allocation_counter.hpp"

namespace hsc::core {
namespace {

constexpr double kTick = 1e-3;

// A device tick record with the members a filter period reads (the device's DeviceSample has
// more; core sees only these).
struct TestTick {
  double cart_pos_m = 0.0;
  double cart_vel_mps = 0.0;
  double cart_acc_mps2 = 0.0;
  double u_user_mps2 = 0.0;
  std::array<double, 3> force_n{};
};

std::vector<TestTick> Batch(int n, double cart_acc, double first_pos, double u_user = 0.0) {
  std::vector<TestTick> batch(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    TestTick& tick = batch[static_cast<std::size_t>(i)];
    tick.cart_acc_mps2 = cart_acc;
    tick.cart_pos_m = first_pos + 0.01 * i;
    tick.cart_vel_mps = 0.5 + i;
    tick.u_user_mps2 = u_user;
    tick.force_n = {0.1 * i, 7.0, 8.0};
  }
  return batch;
}

FilterTickParams Params() {
  FilterTickParams params;
  params.device_tick_s = kTick;
  return params;
}

SharedControlParams WithCriterion(CriterionKind kind, CriterionKind shadow = CriterionKind::kNone) {
  SharedControlParams params;
  params.controller = NominalControllerDefaults();
  params.criterion.kind = kind;
  params.shadow.kind = shadow;
  return params;
}

const State& StepState(FilterTick& tick, const std::vector<TestTick>& batch) {
  tick.Step(std::span<const TestTick>(batch));
  return tick.state();
}

TEST(DeviceTicksInPeriod, SixtyHertzAtOneKilohertzRunsSixteenOrSeventeenTicksAndNeverDrifts) {
  std::int64_t total = 0;
  for (std::int64_t k = 0; k < 6000; ++k) {
    const std::uint32_t ticks = DeviceTicksInPeriod(k, 1.0 / 60.0, kTick);
    ASSERT_TRUE(ticks == 16 || ticks == 17) << "period " << k;
    total += ticks;
    // After every third period exactly 50 ms have passed.
    if ((k + 1) % 3 == 0) {
      ASSERT_EQ(total, (k + 1) / 3 * 50) << "period " << k;
    }
  }
  EXPECT_EQ(total, 100000);
}

TEST(FilterTick, SmallSwingAboutHangingDownMatchesTheDampedOscillatorClosedForm) {
  const FilterTickParams params = Params();
  FilterTick tick(params);
  const double phi0 = 1e-3;
  tick.BeginTrial(nullptr, State(std::numbers::pi + phi0, 0.0, 0.0, 0.0));
  // Linearised about θ = π: φ̈ = −(g/l) φ − c φ̇ with c = b/(m l²).
  const CartPendulumParams& model = params.model;
  const double w0 = std::sqrt(model.gravity_mps2 / model.length_m);
  const double c = model.damping / (model.mass_kg * model.length_m * model.length_m);
  const double zeta = c / (2.0 * w0);
  const double wd = w0 * std::sqrt(1.0 - zeta * zeta);
  const std::vector<TestTick> batch = Batch(17, 0.0, 0.0);
  double t = 0.0;
  for (int period = 0; period < 120; ++period) {
    StepState(tick, batch);
    t += 17 * kTick;
    const double phi =
        phi0 * std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta * w0 / wd * std::sin(wd * t));
    const double got = WrapAngle(tick.state()[kTheta] - std::numbers::pi);
    ASSERT_NEAR(got, phi, 2e-7) << "at t = " << t;
  }
}

TEST(FilterTick, TakesTheCartColumnsFromTheNewestDeviceTick) {
  FilterTick tick(Params());
  tick.BeginTrial(nullptr, State(std::numbers::pi, 0.0, 9.0, 9.0));
  const State& x = StepState(tick, Batch(16, 2.0, 0.25));
  EXPECT_DOUBLE_EQ(x[kCartPos], 0.25 + 0.01 * 15);
  EXPECT_DOUBLE_EQ(x[kCartVel], 0.5 + 15);
  EXPECT_DOUBLE_EQ(tick.last().handle_force_n, 0.1 * 15);
  EXPECT_EQ(tick.last().device_ticks, 16u);
}

TEST(FilterTick, RightwardCartAccelerationTipsTheUprightPendulumLeftInThePicture) {
  const FilterTickParams params = Params();
  FilterTick tick(params);
  tick.BeginTrial(nullptr, State::Zero());
  StepState(tick, Batch(50, 5.0, 0.0));
  EXPECT_LT(BobOffsetX(params.model, tick.state()[kTheta]), 0.0);
}

TEST(FilterTick, OneBatchOfSeventeenEqualsSeventeenBatchesOfOne) {
  FilterTick whole(Params());
  FilterTick split(Params());
  whole.BeginTrial(nullptr, State(2.0, 1.0, 0.0, 0.0));
  split.BeginTrial(nullptr, State(2.0, 1.0, 0.0, 0.0));
  std::vector<TestTick> batch = Batch(17, 0.0, 0.0);
  for (int i = 0; i < 17; ++i) batch[static_cast<std::size_t>(i)].cart_acc_mps2 = 0.7 * i - 3.0;
  StepState(whole, batch);
  for (const TestTick& one : batch) split.Step(std::span<const TestTick>(&one, 1));
  EXPECT_EQ(whole.state(), split.state());
}

TEST(FilterTick, AnEmptyBatchDecidesNothingAndLeavesTheState) {
  FilterTick tick(Params());
  tick.BeginTrial(nullptr, State(1.0, 0.5, 0.1, 0.0));
  const std::vector<TestTick> none;
  EXPECT_EQ(tick.Step(std::span<const TestTick>(none)), nullptr);
  EXPECT_EQ(tick.state(), State(1.0, 0.5, 0.1, 0.0));
  EXPECT_EQ(tick.metrics().samples(), 0);
}

TEST(FilterTick, BeginTrialWrapsTheAngle) {
  FilterTick tick(Params());
  tick.BeginTrial(nullptr, State(3.0 * std::numbers::pi, 0.0, 0.0, 0.0));
  EXPECT_NEAR(tick.state()[kTheta], std::numbers::pi, 1e-12);
}

TEST(FilterTick, WithoutAControlEveryInputIsAcceptedSaturatedAndNoCriterionJudgesIt) {
  const FilterTickParams params = Params();
  FilterTick tick(params);
  tick.BeginTrial(nullptr, State(std::numbers::pi, 0.0, 0.0, 0.0));
  const std::vector<TestTick> batch = Batch(17, 0.0, 0.0, 35.0);
  const PeriodResult* period = tick.Step(std::span<const TestTick>(batch));
  ASSERT_NE(period, nullptr);
  EXPECT_TRUE(period->decision.accepted);
  EXPECT_FALSE(period->criterion_evaluated);
  EXPECT_FALSE(period->decision.shadow_evaluated);
  EXPECT_DOUBLE_EQ(period->u_user, 35.0);
  EXPECT_DOUBLE_EQ(period->decision.u_applied, params.model.u_sat_mps2);
  EXPECT_FALSE(period->metrics.action);  // no criterion judged it: not an action
}

// The period's decision is what the shared control decides at the integrated state on the
// newest input, and the trial's counts are what ComputeTrialMetrics finds over the same
// samples: the console's live figures and the stored metrics agree by construction.
TEST(FilterTick, DecidesAtTheIntegratedStateAndCountsAsComputeTrialMetricsDoes) {
  const FilterTickParams params = Params();
  const SharedControlParams control_params =
      WithCriterion(CriterionKind::kMig, CriterionKind::kOcip);
  SharedControl control(control_params);
  SharedControl reference(control_params);
  FilterTick tick(params);
  const State x0(std::numbers::pi, 0.0, 0.0, 0.0);
  tick.BeginTrial(&control, x0);
  reference.Reset();

  std::mt19937 rng(11);
  std::normal_distribution<double> input(0.0, 6.0);
  State x = x0;
  double cart_pos = 0.0;
  double cart_vel = 0.0;
  std::vector<MetricSample> samples;
  int live_actions = 0;
  int live_rejected = 0;
  for (std::int64_t k = 0; k < 900; ++k) {
    const std::uint32_t n = DeviceTicksInPeriod(k, params.metrics.sample_period_s, kTick);
    const double u_user = input(rng);
    std::vector<TestTick> batch(n);
    for (TestTick& device_tick : batch) {
      const double u = std::clamp(0.5 * u_user, -20.0, 20.0);
      cart_vel += u * kTick;
      cart_pos += cart_vel * kTick;
      device_tick = {cart_pos, cart_vel, u, u_user, {0.0, 0.0, 0.0}};
      x = Rk4Step(params.model, x, u, kTick);
      x[kCartPos] = cart_pos;
      x[kCartVel] = cart_vel;
    }
    const PeriodResult* period = tick.Step(std::span<const TestTick>(batch));
    ASSERT_NE(period, nullptr);
    ASSERT_EQ(period->x, x) << "period " << k;
    const Decision expected = reference.Decide(x, u_user);
    ASSERT_EQ(period->decision.accepted, expected.accepted) << "period " << k;
    ASSERT_EQ(period->decision.u_applied, expected.u_applied) << "period " << k;
    ASSERT_EQ(period->decision.shadow_accepted, expected.shadow_accepted) << "period " << k;
    ASSERT_TRUE(period->criterion_evaluated);
    ASSERT_DOUBLE_EQ(period->t_s, static_cast<double>(k + 1) / 60.0);
    MetricSample sample;
    sample.x = x;
    sample.u_user = u_user;
    sample.criterion_evaluated = true;
    sample.accepted = expected.accepted;
    sample.shadow_evaluated = true;
    sample.shadow_accepted = expected.shadow_accepted;
    samples.push_back(sample);
    if (std::abs(u_user) > params.metrics.pra_deadband_mps2) {
      ++live_actions;
      if (!expected.accepted) ++live_rejected;
    }
  }
  const TrialMetrics stored = ComputeTrialMetrics(samples, params.metrics);
  const TrialMetrics live = tick.metrics().Result();
  EXPECT_EQ(tick.metrics().actions(), live_actions);
  EXPECT_EQ(tick.metrics().rejected_actions(), live_rejected);
  EXPECT_GT(live_rejected, 0);
  EXPECT_EQ(live.actions, stored.actions);
  EXPECT_EQ(live.rejected_actions, stored.rejected_actions);
  EXPECT_EQ(live.pra, stored.pra);
  EXPECT_EQ(live.shadow_pra, stored.shadow_pra);
  EXPECT_EQ(live.rms_error, stored.rms_error);
  EXPECT_EQ(live.ergodic_metric, stored.ergodic_metric);
  EXPECT_EQ(live.balance_time_s, stored.balance_time_s);
}

TEST(FilterTick, APeriodAllocatesNothingAfterConstruction) {
  SharedControl control(WithCriterion(CriterionKind::kMig, CriterionKind::kOcip));
  FilterTick tick(Params());
  const std::vector<TestTick> batch = Batch(17, 1.0, 0.0, 4.0);
  std::uint64_t allocations = 0;
  {
    hsc::test::ScopedAllocationCounter counter;
    tick.BeginTrial(&control, State(std::numbers::pi, 0.0, 0.0, 0.0));
    for (int k = 0; k < 600; ++k) tick.Step(std::span<const TestTick>(batch));
    (void)FilterTick::Rest(State(std::numbers::pi, 0.0, 0.0, 0.0),
                           std::span<const TestTick>(batch));
    (void)tick.metrics().Result();
    allocations = counter.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(tick.metrics().samples(), 600);
}

TEST(FilterTick, RestShowsTheRestingPendulumOverTheNewestCart) {
  const std::vector<TestTick> batch = Batch(16, 0.0, 0.3);
  const State x =
      FilterTick::Rest(State(std::numbers::pi, 0.0, 0.0, 0.0), std::span<const TestTick>(batch));
  EXPECT_EQ(x, State(std::numbers::pi, 0.0, 0.3 + 0.01 * 15, 0.5 + 15));
  const std::vector<TestTick> none;
  EXPECT_EQ(
      FilterTick::Rest(State(std::numbers::pi, 1.0, 2.0, 3.0), std::span<const TestTick>(none)),
      State(std::numbers::pi, 1.0, 2.0, 3.0));
}

TEST(FilterTick, RefusesADeviceTickThatIsNotPositive) {
  FilterTickParams params = Params();
  params.device_tick_s = 0.0;
  EXPECT_THROW(FilterTick{params}, std::invalid_argument);
}

}  // namespace
}  // namespace hsc::core
