#include "hsc/ui/operator_intent.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace hsc::ui {
namespace {

TEST(OperatorIntent, EveryIntentHasItsOwnName) {
  std::set<std::string> names;
  for (int i = 0; i <= static_cast<int>(OperatorIntent::kAddNote); ++i) {
    names.insert(ToString(static_cast<OperatorIntent>(i)));
  }
  EXPECT_EQ(names.size(), 10u);
  EXPECT_EQ(names.count("unknown"), 0u);
}

// The names the window probe prints for the keys it receives (window_sink_test reads them) and
// the state machine's refusals quote.
TEST(OperatorIntent, NamesAreTheOnesTheProbeAndTheRefusalsPrint) {
  EXPECT_STREQ(ToString(OperatorIntent::kNone), "none");
  EXPECT_STREQ(ToString(OperatorIntent::kStartOrContinue), "start_or_continue");
  EXPECT_STREQ(ToString(OperatorIntent::kPause), "pause");
  EXPECT_STREQ(ToString(OperatorIntent::kAbortTrial), "abort_trial");
  EXPECT_STREQ(ToString(OperatorIntent::kEmergencyStop), "emergency_stop");
  EXPECT_STREQ(ToString(OperatorIntent::kResetDevice), "reset_device");
  EXPECT_STREQ(ToString(OperatorIntent::kConfirmEnable), "confirm_enable");
  EXPECT_STREQ(ToString(OperatorIntent::kQuit), "quit");
  EXPECT_STREQ(ToString(OperatorIntent::kConfirmSetupStep), "confirm_setup_step");
  EXPECT_STREQ(ToString(OperatorIntent::kAddNote), "add_note");
}

TEST(OperatorIntent, AValueOutsideTheIntentsIsUnknown) {
  EXPECT_STREQ(ToString(static_cast<OperatorIntent>(200)), "unknown");
}

}  // namespace
}  // namespace hsc::ui
