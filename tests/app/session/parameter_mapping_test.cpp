#include "hsc/app/session/parameter_mapping.hpp"

#include <gtest/gtest.h>

#include <string>

#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::app {
namespace {

// A set's shared control is the protocol's controller with the set's criteria; the metrics and
// the start are the protocol's. The demo's unassisted group shadows MIG in set 2.
TEST(ParameterMapping, EachSetRunsTheProtocolsControllerWithItsOwnCriterionAndShadow) {
  const protocols::Protocol protocol =
      protocols::LoadProtocolFile(std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json");
  const SessionPlan plan =
      BuildSessionPlan(protocol, protocols::BuildSchedule(protocol, "unassisted"), 1);
  ASSERT_EQ(plan.set_controls.size(), 3u);
  for (const core::SharedControlParams& set : plan.set_controls) {
    EXPECT_EQ(set.controller, protocol.controller);
    EXPECT_EQ(set.criterion.kind, core::CriterionKind::kNone);
    EXPECT_EQ(set.filter.on_reject, core::RejectAction::kZero);
  }
  EXPECT_EQ(plan.set_controls[0].shadow.kind, core::CriterionKind::kNone);
  EXPECT_EQ(plan.set_controls[1].shadow.kind, core::CriterionKind::kMig);
  EXPECT_EQ(plan.set_controls[1].shadow.mig_nominal, core::MigNominal::kZero);
  EXPECT_EQ(plan.set_controls[2].shadow.kind, core::CriterionKind::kNone);
  EXPECT_EQ(plan.metrics, protocol.metrics);
  EXPECT_EQ(plan.metrics.sample_period_s, 1.0 / 60.0);
  EXPECT_EQ(plan.initial_state, core::State(protocol.task.initial_theta_rad, 0.0, 0.0, 0.0));
  EXPECT_EQ(plan.trials[3].assistance, "none");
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
