#include "hsc/app/timing/decision_timing.hpp"

#include <gtest/gtest.h>

#include "hsc/core/control/nominal_controller.hpp"

namespace hsc::timing {
namespace {

core::SharedControlParams MigParams() {
  core::SharedControlParams params;
  params.controller = core::NominalControllerDefaults();
  params.criterion.kind = core::CriterionKind::kMig;
  return params;
}

TEST(DecisionTiming, MeasuresTheAskedNumberGoingRoundTheStatesAndAllocatesNothing) {
  const core::SacPhaseStates recorded = core::RecordSacPhaseStates(1, 5);
  ASSERT_FALSE(recorded.states.empty());
  const std::size_t asked = recorded.states.size() + 7;
  const DecisionTiming t = MeasureDecisions(MigParams(), recorded, asked);
  ASSERT_EQ(t.durations_us.size(), asked);
  for (const double us : t.durations_us) EXPECT_GE(us, 0.0);
  EXPECT_EQ(t.allocations, 0u);
  EXPECT_EQ(t.non_sac, 0u);  // every state was recorded in SAC mode
}

TEST(DecisionTiming, NoStatesGiveNoDecisions) {
  const DecisionTiming t = MeasureDecisions(MigParams(), core::SacPhaseStates{}, 10);
  EXPECT_TRUE(t.durations_us.empty());
  EXPECT_EQ(t.allocations, 0u);
}

}  // namespace
}  // namespace hsc::timing
