#include "hsc/core/metrics/trial_metrics_accumulator.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "hsc/tests/support/allocation_counter.hpp"

namespace hsc::core {
namespace {

// A trial that swings through the success region now and then, with inputs of every size and
// both criteria's verdicts mixed.
std::vector<MetricSample> MixedTrial(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> input(0.0, 2.0);
  std::bernoulli_distribution coin(0.3);
  std::vector<MetricSample> samples(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    MetricSample& s = samples[static_cast<std::size_t>(i)];
    const double phase = 0.01 * i;
    s.x = State(std::numbers::pi * std::cos(phase), 0.3 * std::sin(phase),
                0.2 * std::sin(3 * phase), 0.1);
    s.u_user = input(rng);
    s.criterion_evaluated = i >= 10;
    s.accepted = !coin(rng);
    s.shadow_evaluated = true;
    s.shadow_accepted = !coin(rng);
  }
  return samples;
}

void ExpectSame(const TrialMetrics& a, const TrialMetrics& b) {
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.time_to_success_s, b.time_to_success_s);
  EXPECT_EQ(a.balance_time_s, b.balance_time_s);
  EXPECT_EQ(a.rms_error, b.rms_error);
  EXPECT_EQ(a.ergodic_metric, b.ergodic_metric);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.rejected_actions, b.rejected_actions);
  EXPECT_EQ(a.pra, b.pra);
  EXPECT_EQ(a.shadow_pra, b.shadow_pra);
  EXPECT_EQ(a.shadow_rejected_actions, b.shadow_rejected_actions);
}

TEST(TrialMetricsAccumulator, EveryPrefixHasTheMetricsOfThatPartOfTheTrial) {
  const MetricParams params;
  const std::vector<MetricSample> samples = MixedTrial(1200, 3);
  TrialMetricsAccumulator accumulator(params);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    accumulator.Add(samples[i]);
    if ((i + 1) % 300 != 0) continue;
    const TrialMetrics whole =
        ComputeTrialMetrics(std::span<const MetricSample>(samples.data(), i + 1), params);
    ExpectSame(accumulator.Result(), whole);
    EXPECT_EQ(accumulator.success(), whole.success);
    EXPECT_EQ(accumulator.balance_time_s(), whole.balance_time_s);
    EXPECT_EQ(accumulator.actions(), whole.actions);
    EXPECT_EQ(accumulator.rejected_actions(), whole.rejected_actions);
  }
  EXPECT_TRUE(accumulator.success());
  EXPECT_GT(accumulator.rejected_actions(), 0);
}

TEST(TrialMetricsAccumulator, IncrementsSayWhatEachSampleAdded) {
  TrialMetricsAccumulator accumulator(MetricParams{});
  MetricSample in_region;  // at the goal, no input
  const MetricIncrement a = accumulator.Add(in_region);
  EXPECT_TRUE(a.in_region);
  EXPECT_FALSE(a.action);
  MetricSample rejected;
  rejected.x = State(1.0, 0.0, 0.0, 0.0);
  rejected.u_user = -3.0;
  rejected.criterion_evaluated = true;
  rejected.accepted = false;
  const MetricIncrement b = accumulator.Add(rejected);
  EXPECT_FALSE(b.in_region);
  EXPECT_TRUE(b.action);
  EXPECT_TRUE(b.rejected_action);
  MetricSample below_dead_band = rejected;
  below_dead_band.u_user = 0.4;
  const MetricIncrement c = accumulator.Add(below_dead_band);
  EXPECT_FALSE(c.action);
  EXPECT_FALSE(c.rejected_action);
  EXPECT_EQ(accumulator.samples(), 3);
  EXPECT_EQ(accumulator.actions(), 1);
  EXPECT_DOUBLE_EQ(accumulator.balance_time_s(), 1.0 / 60.0);
}

TEST(TrialMetricsAccumulator, ResetStartsAFreshTrial) {
  const MetricParams params;
  const std::vector<MetricSample> first = MixedTrial(500, 1);
  const std::vector<MetricSample> second = MixedTrial(700, 2);
  TrialMetricsAccumulator accumulator(params);
  for (const MetricSample& s : first) accumulator.Add(s);
  accumulator.Reset();
  EXPECT_EQ(accumulator.samples(), 0);
  EXPECT_FALSE(accumulator.success());
  for (const MetricSample& s : second) accumulator.Add(s);
  ExpectSame(accumulator.Result(), ComputeTrialMetrics(second, params));
}

TEST(TrialMetricsAccumulator, AnEmptyTrialHasNoMetrics) {
  TrialMetricsAccumulator accumulator(MetricParams{});
  EXPECT_THROW(accumulator.Result(), std::invalid_argument);
}

TEST(TrialMetricsAccumulator, RefusesBadParameters) {
  MetricParams params;
  params.ergodic_basis_per_dim = 0;
  EXPECT_THROW(TrialMetricsAccumulator{params}, std::invalid_argument);
}

TEST(TrialMetricsAccumulator, AddAndResultAllocateNothingAfterConstruction) {
  const std::vector<MetricSample> samples = MixedTrial(600, 4);
  TrialMetricsAccumulator accumulator(MetricParams{});
  std::uint64_t allocations = 0;
  {
    hsc::test::ScopedAllocationCounter counter;
    accumulator.Reset();
    for (const MetricSample& s : samples) accumulator.Add(s);
    (void)accumulator.Result();
    allocations = counter.allocations();
  }
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace hsc::core
