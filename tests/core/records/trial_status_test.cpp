#include "hsc/core/records/trial_status.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace hsc::core {
namespace {

TEST(TrialStatus, EachStatusHasItsWordAndReadsBackFromIt) {
  EXPECT_EQ(ToString(TrialStatus::kRunning), "running");
  EXPECT_EQ(ToString(TrialStatus::kComplete), "complete");
  EXPECT_EQ(ToString(TrialStatus::kAborted), "aborted");
  EXPECT_EQ(ToString(TrialStatus::kIncomplete), "incomplete");
  ASSERT_EQ(kTrialStatuses.size(), 4u);
  for (TrialStatus s : kTrialStatuses) EXPECT_EQ(ParseTrialStatus(ToString(s)), s);
  static_assert(ToString(TrialStatus::kAborted) == "aborted", "the text is known when compiled");
}

TEST(TrialStatus, UnknownTextIsRefusedNamingItAndTheAcceptedWords) {
  for (const char* text : {"done", "Complete", "complete ", ""}) {
    try {
      ParseTrialStatus(text);
      FAIL() << "accepted \"" << text << "\"";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("\"" + std::string(text) + "\""), std::string::npos) << what;
      EXPECT_NE(what.find("expected running, complete, aborted or incomplete"), std::string::npos)
          << what;
    }
  }
}

}  // namespace
}  // namespace hsc::core
