#include "hsc/core/control/sac_phase_states.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hsc/core/control/nominal_controller.hpp"

namespace hsc::core {
namespace {

TEST(RandomTrialStart, DrawsWithinTheTrialStartRanges) {
  std::mt19937 rng(3);
  for (int i = 0; i < 500; ++i) {
    const State x = RandomTrialStart(rng);
    EXPECT_GT(x(0), -std::numbers::pi - 1e-12);
    EXPECT_LE(x(0), std::numbers::pi + 1e-12);
    EXPECT_LE(std::abs(x(1)), 2.0);
    EXPECT_LE(std::abs(x(2)), 1.0);
    EXPECT_EQ(x(3), 0.0);
  }
}

TEST(SacPhaseStates, EveryRecordedStateIsOneWhereTheControllerIsInSac) {
  const SacPhaseStates recorded = RecordSacPhaseStates(4, 99);
  ASSERT_FALSE(recorded.states.empty());
  ASSERT_EQ(recorded.states.size(), recorded.segment_start.size());
  EXPECT_TRUE(recorded.segment_start.front());
  // Replaying through a fresh controller, reset at each segment, reproduces the SAC mode.
  NominalController controller(NominalControllerDefaults());
  for (std::size_t i = 0; i < recorded.states.size(); ++i) {
    if (recorded.segment_start[i]) controller.Reset();
    controller.Step(recorded.states[i]);
    ASSERT_EQ(controller.mode(), ControllerMode::kSac) << "state " << i;
  }
}

TEST(SacPhaseStates, TheFirstSegmentIsTheSwingUpFromHanging) {
  const SacPhaseStates recorded = RecordSacPhaseStates(1, 5);
  ASSERT_FALSE(recorded.states.empty());
  EXPECT_DOUBLE_EQ(recorded.states.front()(0), std::numbers::pi);
  for (std::size_t i = 1; i < recorded.segment_start.size(); ++i) {
    EXPECT_FALSE(recorded.segment_start[i]);
  }
}

TEST(SacPhaseStates, AreTheSameForTheSameSeedAndDifferForAnother) {
  const SacPhaseStates a = RecordSacPhaseStates(3, 11);
  const SacPhaseStates b = RecordSacPhaseStates(3, 11);
  const SacPhaseStates c = RecordSacPhaseStates(3, 12);
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t i = 0; i < a.states.size(); ++i) EXPECT_EQ(a.states[i], b.states[i]);
  EXPECT_EQ(a.segment_start, b.segment_start);
  const bool same = a.states.size() == c.states.size() &&
                    std::equal(a.states.begin(), a.states.end(), c.states.begin());
  EXPECT_FALSE(same);
}

}  // namespace
}  // namespace hsc::core
