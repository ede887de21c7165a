#include "hsc/protocols/settings.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace hsc::protocols {
namespace {

// What a protocol adds to core's parameters; core's own defaults are tested with core.
TEST(Settings, TaskDefaultsStartHangingDownOnTheLabsTrackAndScale) {
  const TaskSettings t;
  EXPECT_EQ(t.initial_theta_rad, std::numbers::pi);
  EXPECT_EQ(t.track_half_length_m, 5.0);
  EXPECT_EQ(t.cart_per_arm, 10.0);
}

TEST(Settings, TheDefaultAssistanceIsUnassistedWithoutAShadow) {
  const AssistanceSettings a;
  EXPECT_EQ(a.criterion, core::CriterionParams{});
  EXPECT_EQ(a.criterion.kind, core::CriterionKind::kNone);
  EXPECT_FALSE(a.shadow.has_value());
}

TEST(Settings, EqualityComparesEveryField) {
  const TaskSettings task;
  TaskSettings other = task;
  EXPECT_EQ(task, other);
  other.cart_per_arm = 11.0;
  EXPECT_NE(task, other);
  other = task;
  other.initial_theta_rad = 3.0;
  EXPECT_NE(task, other);
  const AssistanceSettings unassisted;
  AssistanceSettings shadowed;
  shadowed.shadow = core::CriterionParams{};
  EXPECT_NE(unassisted, shadowed);
  AssistanceSettings ocip;
  ocip.criterion.ocip_indifference_enabled = true;
  EXPECT_NE(unassisted, ocip);
}

}  // namespace
}  // namespace hsc::protocols
