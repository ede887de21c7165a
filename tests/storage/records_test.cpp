#include "hsc/storage/records.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace hsc::storage {
namespace {

// A trial's status is core's (tests/core/records/trial_status_test.cpp); a session's is here.
TEST(Records, SessionStatusesRoundTripThroughTheirText) {
  for (SessionStatus s : {SessionStatus::kRunning, SessionStatus::kComplete,
                          SessionStatus::kAborted, SessionStatus::kIncomplete}) {
    EXPECT_EQ(ParseSessionStatus(ToString(s)), s);
  }
  EXPECT_STREQ(ToString(SessionStatus::kIncomplete), "incomplete");
}

TEST(Records, UnknownSessionStatusIsNamedWithTheAcceptedValues) {
  try {
    ParseSessionStatus("done");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"done\""), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("complete"), std::string::npos);
  }
  EXPECT_THROW(ParseSessionStatus(""), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::storage
