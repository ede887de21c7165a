#include "hsc/core/metrics/trial_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace hsc::core {
namespace {

constexpr double kFilterPeriodS = 1.0 / 60.0;

std::vector<MetricSample> Constant(const State& x, int n) {
  std::vector<MetricSample> samples(n);
  for (MetricSample& s : samples) s.x = x;
  return samples;
}

// The defaults are the paper's (ARCHITECTURE §3, core/README.md "Defaults"), restated from the
// design text.
TEST(MetricParams, DefaultsAreThePapers) {
  const MetricParams m;
  EXPECT_EQ(m.sample_period_s, kFilterPeriodS);
  EXPECT_EQ(m.region_theta_rad, 0.15);
  EXPECT_EQ(m.region_theta_dot_radps, 0.6);
  EXPECT_EQ(m.rms_variant, RmsVariant::kAngleOnly);
  EXPECT_EQ(m.ergodic_basis_per_dim, 10);
  EXPECT_EQ(m.ergodic_theta_half_range_rad, std::numbers::pi);
  EXPECT_EQ(m.ergodic_theta_dot_half_range_radps, 10.0);
  EXPECT_EQ(m.pra_deadband_mps2, 0.5);
}

// Stored trials' parameters say "angle-only" and "full-state": these spellings never change.
TEST(RmsVariantNames, AreTheStoredSpellingsAndNothingElseParses) {
  EXPECT_EQ(ToString(RmsVariant::kAngleOnly), "angle-only");
  EXPECT_EQ(ToString(RmsVariant::kFullState), "full-state");
  EXPECT_EQ(ParseRmsVariant("angle-only"), RmsVariant::kAngleOnly);
  EXPECT_EQ(ParseRmsVariant("full-state"), RmsVariant::kFullState);
  EXPECT_THROW(ParseRmsVariant("angle"), std::invalid_argument);
  EXPECT_THROW(ParseRmsVariant("full_state"), std::invalid_argument);
}

TEST(TrialMetrics, ConstantTrajectoryAtTheGoal) {
  const MetricParams params;
  const TrialMetrics m = ComputeTrialMetrics(Constant(State::Zero(), 1800), params);
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.time_to_success_s, 0.0);
  EXPECT_NEAR(m.balance_time_s, 30.0, 1e-9);
  EXPECT_EQ(m.rms_error, 0.0);
  EXPECT_FALSE(m.pra.has_value());
  EXPECT_FALSE(m.shadow_pra.has_value());
  // No criterion judged a sample: no count of rejections, applied or shadow.
  EXPECT_EQ(m.actions, 0);
  EXPECT_FALSE(m.rejected_actions.has_value());
  EXPECT_FALSE(m.shadow_rejected_actions.has_value());
}

TEST(TrialMetrics, HangingDownHasRmsOneAndNeverSucceeds) {
  const TrialMetrics m =
      ComputeTrialMetrics(Constant(State(std::numbers::pi, 0, 0, 0), 600), MetricParams{});
  EXPECT_FALSE(m.success);
  EXPECT_NEAR(m.time_to_success_s, 10.0, 1e-9);
  EXPECT_EQ(m.balance_time_s, 0.0);
  EXPECT_NEAR(m.rms_error, 1.0, 1e-12);
}

TEST(TrialMetrics, UniformRotationHasAngleOnlyRmsOneOverRootThree) {
  // θ sweeps (−π, π] uniformly (midpoints of n equal cells), a full turn per trial.
  const int n = 6000;
  std::vector<MetricSample> samples(n);
  for (int i = 0; i < n; ++i) {
    samples[i].x = State(-std::numbers::pi + (i + 0.5) * 2.0 * std::numbers::pi / n,
                         2.0 * std::numbers::pi / (n * kFilterPeriodS), 0, 0);
  }
  const TrialMetrics m = ComputeTrialMetrics(samples, MetricParams{});
  EXPECT_NEAR(m.rms_error, 1.0 / std::sqrt(3.0), 1e-6);
}

TEST(TrialMetrics, FullStateRmsIncludesEveryComponent) {
  MetricParams params;
  params.rms_variant = RmsVariant::kFullState;
  const TrialMetrics m = ComputeTrialMetrics(Constant(State(0.3, 0.4, 1.2, 0.0), 10), params);
  EXPECT_NEAR(m.rms_error, std::sqrt(0.09 + 0.16 + 1.44) / std::numbers::pi, 1e-12);
  EXPECT_EQ(ParseRmsVariant(ToString(RmsVariant::kFullState)), RmsVariant::kFullState);
}

TEST(TrialMetrics, BalanceTimeIsCumulativeOverTwoEntries) {
  std::vector<MetricSample> samples = Constant(State(1.0, 0, 0, 0), 600);
  for (int i = 120; i < 180; ++i) samples[i].x = State(0.1, 0.5, 0, 0);    // 1 s inside
  for (int i = 300; i < 390; ++i) samples[i].x = State(-0.1, -0.2, 0, 0);  // 1.5 s inside
  samples[200].x = State(0.1, 0.7, 0, 0);  // θ̇ outside the region
  const TrialMetrics m = ComputeTrialMetrics(samples, MetricParams{});
  EXPECT_TRUE(m.success);
  EXPECT_NEAR(m.time_to_success_s, 2.0, 1e-9);
  EXPECT_NEAR(m.balance_time_s, 2.5, 1e-9);
}

TEST(TrialMetrics, PraCountsRejectedActionsAboveTheDeadBand) {
  std::vector<MetricSample> samples = Constant(State(1.0, 0, 0, 0), 10);
  const double inputs[10] = {0.0, 0.4, -0.5, 0.6, -3.0, 2.0, 1.0, -0.6, 5.0, 0.1};
  const bool accepted[10] = {false, false, false, true, false, true, false, true, true, false};
  for (int i = 0; i < 10; ++i) {
    samples[i].u_user = inputs[i];
    samples[i].criterion_evaluated = true;
    samples[i].accepted = accepted[i];
  }
  // Actions (|u| > 0.5): 0.6, −3, 2, 1, −0.6, 5 → six, of which −3 and 1 rejected.
  const TrialMetrics m = ComputeTrialMetrics(samples, MetricParams{});
  ASSERT_TRUE(m.pra.has_value());
  EXPECT_EQ(m.actions, 6);
  EXPECT_EQ(m.rejected_actions, 2);
  EXPECT_DOUBLE_EQ(*m.pra, 2.0 / 6.0);
  EXPECT_FALSE(m.shadow_pra.has_value());
  EXPECT_FALSE(m.shadow_rejected_actions.has_value());
  // A wider dead-band leaves −3 and 5 (−3 rejected).
  MetricParams wide;
  wide.pra_deadband_mps2 = 2.5;
  EXPECT_DOUBLE_EQ(*ComputeTrialMetrics(samples, wide).pra, 0.5);
}

TEST(TrialMetrics, PraIsEmptyWithoutACriterionAndShadowPraIsReportedApart) {
  std::vector<MetricSample> samples = Constant(State(1.0, 0, 0, 0), 4);
  const double inputs[4] = {2.0, -2.0, 3.0, 0.1};
  for (int i = 0; i < 4; ++i) {
    samples[i].u_user = inputs[i];
    samples[i].accepted = false;  // ignored: no criterion judged these samples
    samples[i].shadow_evaluated = true;
    samples[i].shadow_accepted = i != 1;
  }
  const TrialMetrics m = ComputeTrialMetrics(samples, MetricParams{});
  EXPECT_FALSE(m.pra.has_value());
  EXPECT_FALSE(m.rejected_actions.has_value());
  EXPECT_EQ(m.actions, 0) << "actions count the samples an applied criterion judged";
  // Of the shadow's three actions (2, −2, 3) it would have rejected −2.
  ASSERT_TRUE(m.shadow_pra.has_value());
  EXPECT_DOUBLE_EQ(*m.shadow_pra, 1.0 / 3.0);
  EXPECT_EQ(m.shadow_rejected_actions, 1);
}

TEST(TrialMetrics, RejectsBadParametersAndEmptyTrialsNamingThem) {
  MetricParams params;
  params.ergodic_basis_per_dim = 0;
  try {
    ComputeTrialMetrics(Constant(State::Zero(), 3), params);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ergodic_basis_per_dim = 0"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ComputeTrialMetrics({}, MetricParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::core
