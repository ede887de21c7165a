#include "hsc/app/session/parameter_mapping.hpp"

#include <gtest/gtest.h>

#include <string>

#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::app {
namespace {

// The protocol's defaults and core's defaults are written down in two places; they must be the
// same numbers (core's are the ones its swing-up tests validate).
TEST(ParameterMapping, ProtocolDefaultsMapOntoCoreDefaultsFieldByField) {
  const core::NominalControllerParams core_defaults = core::NominalControllerDefaults();
  const core::NominalControllerParams mapped =
      ToControllerParams(protocols::TaskSettings{}, protocols::ControllerSettings{});
  EXPECT_EQ(mapped.sac.horizon_s, core_defaults.sac.horizon_s);
  EXPECT_EQ(mapped.sac.gamma, core_defaults.sac.gamma);
  EXPECT_EQ(mapped.sac.beta, core_defaults.sac.beta);
  EXPECT_EQ(mapped.sac.lambda0_s, core_defaults.sac.lambda0_s);
  EXPECT_EQ(mapped.sac.omega, core_defaults.sac.omega);
  EXPECT_EQ(mapped.sac.line_search_steps, core_defaults.sac.line_search_steps);
  EXPECT_EQ(mapped.cost.q_theta, core_defaults.cost.q_theta);
  EXPECT_EQ(mapped.cost.q_theta_dot, core_defaults.cost.q_theta_dot);
  EXPECT_EQ(mapped.cost.q_cart_pos, core_defaults.cost.q_cart_pos);
  EXPECT_EQ(mapped.cost.q_cart_vel, core_defaults.cost.q_cart_vel);
  EXPECT_EQ(mapped.cost.r_control, core_defaults.cost.r_control);
  EXPECT_EQ(mapped.lqr.q_theta, core_defaults.lqr.q_theta);
  EXPECT_EQ(mapped.lqr.r_control, core_defaults.lqr.r_control);
  EXPECT_EQ(mapped.handover.enter_theta_rad, core_defaults.handover.enter_theta_rad);
  EXPECT_EQ(mapped.handover.exit_theta_dot_radps, core_defaults.handover.exit_theta_dot_radps);
  EXPECT_EQ(mapped.period_s, core_defaults.period_s);
  const core::MetricParams metrics = ToMetricParams(protocols::MetricSettings{}, 1.0 / 60.0);
  const core::MetricParams metric_defaults;
  EXPECT_EQ(metrics.region_theta_rad, metric_defaults.region_theta_rad);
  EXPECT_EQ(metrics.region_theta_dot_radps, metric_defaults.region_theta_dot_radps);
  EXPECT_EQ(metrics.ergodic_basis_per_dim, metric_defaults.ergodic_basis_per_dim);
  EXPECT_EQ(metrics.pra_deadband_mps2, metric_defaults.pra_deadband_mps2);
  EXPECT_EQ(metrics.rms_variant, metric_defaults.rms_variant);
}

TEST(ParameterMapping, TheMigStudysTrainingGroupGetsMigInSetTwoOnly) {
  const protocols::Protocol protocol =
      protocols::LoadProtocolFile(std::string(HSC_SOURCE_DIR) + "/assets/protocols/mig-study.json");
  const protocols::ParticipantSchedule schedule = protocols::BuildSchedule(protocol, "training");
  const SessionPlan plan = BuildSessionPlan(protocol, schedule, 1);
  ASSERT_EQ(plan.trials.size(), 90u);
  ASSERT_EQ(plan.set_controls.size(), 3u);
  EXPECT_EQ(plan.set_controls[0].criterion.kind, core::CriterionKind::kNone);
  EXPECT_EQ(plan.set_controls[1].criterion.kind, core::CriterionKind::kMig);
  EXPECT_EQ(plan.set_controls[1].criterion.mig_nominal, core::MigNominal::kZero);
  EXPECT_EQ(plan.set_controls[2].criterion.kind, core::CriterionKind::kNone);
  EXPECT_EQ(plan.trials[30].assistance, "mig");
  EXPECT_EQ(plan.trials[30].position.set_index, 1);
  EXPECT_EQ(plan.trials[30].position.trial_in_set, 0);
  EXPECT_DOUBLE_EQ(plan.timings.trial_s, 30.0);
}

TEST(ParameterMapping, AResumedPlanStartsAtTheCursorsTrialAndAttempt) {
  const protocols::Protocol protocol =
      protocols::LoadProtocolFile(std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json");
  const protocols::ParticipantSchedule schedule = protocols::BuildSchedule(protocol, "assisted");
  const SessionPlan plan = BuildSessionPlan(protocol, schedule, 1, 2, 3, 2);
  EXPECT_EQ(plan.first_index, 5);  // set 2, trial 3 of three-trial sets
  EXPECT_EQ(plan.first_attempt, 2);
  EXPECT_THROW(BuildSessionPlan(protocol, schedule, 1, 4, 1, 1), std::invalid_argument);
  EXPECT_THROW(BuildSessionPlan(protocol, schedule, 2, 1, 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::app
