#include "hsc/storage/records.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hsc::storage {
namespace {

TEST(Records, StatusesRoundTripThroughTheirText) {
  for (TrialStatus s : {TrialStatus::kRunning, TrialStatus::kComplete, TrialStatus::kAborted,
                        TrialStatus::kIncomplete}) {
    EXPECT_EQ(ParseTrialStatus(ToString(s)), s);
  }
  for (SessionStatus s : {SessionStatus::kRunning, SessionStatus::kComplete,
                          SessionStatus::kAborted, SessionStatus::kIncomplete}) {
    EXPECT_EQ(ParseSessionStatus(ToString(s)), s);
  }
  EXPECT_STREQ(ToString(TrialStatus::kIncomplete), "incomplete");
}

TEST(Records, UnknownStatusIsNamedWithTheAcceptedValues) {
  try {
    ParseTrialStatus("done");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"done\""), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("complete"), std::string::npos);
  }
  EXPECT_THROW(ParseSessionStatus(""), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::storage
