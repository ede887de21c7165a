#include "hsc/protocols/detail/schedule_sections.hpp"

#include <gtest/gtest.h>

#include <string>

#include "../protocol_text.hpp"

namespace hsc::protocols::detail {
namespace {

using test::LoadError;
using test::WithTiming;

TEST(ProtocolLoaderFaults, ADurationBeyondWhatAStudyCanMeanIsRefusedNamingTheRange) {
  EXPECT_EQ(
      LoadError(WithTiming("trial_duration_s", "1e300")),
      "p.json: /timing/trial_duration_s: expected a number of seconds in (0, 600], got 1e+300");
  EXPECT_EQ(LoadError(WithTiming("countdown_s", "61")),
            "p.json: /timing/countdown_s: expected a number of seconds in (0, 60], got 61");
  EXPECT_EQ(LoadError(WithTiming("rest_between_trials_s", "3600.5")),
            "p.json: /timing/rest_between_trials_s: expected a number of seconds in (0, 3600], got "
            "3600.5");
  EXPECT_EQ(LoadError(WithTiming("rest_between_sets_s", "1e9")),
            "p.json: /timing/rest_between_sets_s: expected a number of seconds in (0, 3600], got "
            "1000000000.0");
  EXPECT_EQ(LoadError(WithTiming("trial_duration_s", "600")), "(loaded)");
}

TEST(ProtocolLoaderFaults, ASessionLongerThanEightHoursIsRefused) {
  // 1000 trials of 30 s with a 2-s countdown and 4-s rests: 10.0 h.
  std::string text = WithTiming("trial_duration_s", "30");
  const std::string four = "\"trials\": 4";
  text.replace(text.find(four), four.size(), "\"trials\": 1000");
  const std::string error = LoadError(text);
  EXPECT_EQ(error.rfind("p.json: /sessions/0: expected a session of at most 8 h", 0), 0u) << error;
  EXPECT_NE(error.find("got 10.0 h"), std::string::npos) << error;
}

TEST(ScheduleSections, SessionsKeepTheirWindowsAndSetsInOrder) {
  const Context c("s.json");
  const Json sessions = Json::parse(R"([
    {"id": "s1", "day_offset": 0, "sets": [{"id": "a", "trials": 2}, {"id": "b", "trials": 3}]},
    {"id": "s2", "day_offset": 7, "window": {"earliest_day": 6, "latest_day": 8},
     "sets": [{"id": "a", "trials": 1}]}])");
  const std::vector<SessionSpec> s = ReadSessions(c, sessions, "/sessions");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].earliest_day, 0);
  EXPECT_EQ(s[0].latest_day, 0);
  ASSERT_EQ(s[0].sets.size(), 2u);
  EXPECT_EQ(s[0].sets[1].id, "b");
  EXPECT_EQ(s[0].sets[1].trials, 3);
  EXPECT_EQ(s[1].day_offset, 7);
  EXPECT_EQ(s[1].earliest_day, 6);
  EXPECT_EQ(s[1].latest_day, 8);
}

TEST(ScheduleSections, TimingNeedsEveryDuration) {
  const Context c("t.json");
  const auto refused = test::RefusalOf([&] {
    ReadTiming(c, Json::parse(R"({"trial_duration_s": 30, "countdown_s": 3,
                                  "rest_between_trials_s": 3})"),
               "/timing");
  });
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(std::string(refused->what()),
            "t.json: /timing: missing required key \"rest_between_sets_s\"");
}

}  // namespace
}  // namespace hsc::protocols::detail
