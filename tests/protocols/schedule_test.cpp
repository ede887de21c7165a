#include "hsc/protocols/schedule.hpp"

#include <gtest/gtest.h>

#include "protocols_test_util.hpp"

namespace hsc::protocols {
namespace {

// (session id, set id) → criterion kind of every set in a group's schedule.
std::map<std::pair<std::string, std::string>, core::CriterionKind> CriteriaOf(
    const Protocol& p, const std::string& group) {
  std::map<std::pair<std::string, std::string>, core::CriterionKind> out;
  for (const ScheduledSession& s : BuildSchedule(p, group).sessions) {
    for (const ScheduledSet& set : s.sets) out[{s.id, set.id}] = set.assistance.criterion.kind;
  }
  return out;
}

TEST(Schedule, MigStudyTrainingGetsMigOnlyInSetTwoControlNever) {
  const Protocol p = test::LoadShipped("mig-study");
  using C = core::CriterionKind;
  EXPECT_EQ(CriteriaOf(p, "training"),
            (std::map<std::pair<std::string, std::string>, C>{{{"session1", "set1"}, C::kNone},
                                                              {{"session1", "set2"}, C::kMig},
                                                              {{"session1", "set3"}, C::kNone}}));
  for (const auto& [where, type] : CriteriaOf(p, "control")) EXPECT_EQ(type, C::kNone);
  const ParticipantSchedule s = BuildSchedule(p, "training");
  EXPECT_EQ(s.sessions[0].sets[1].assistance.criterion.mig_nominal, core::MigNominal::kZero);
  EXPECT_EQ(s.timing.trial_duration_s, 30.0);
}

TEST(Schedule, OcipStudyTrainingInSessionOneNonTrainingInSessionTwoControlNever) {
  const Protocol p = test::LoadShipped("ocip-study");
  using C = core::CriterionKind;
  using M = std::map<std::pair<std::string, std::string>, C>;
  EXPECT_EQ(CriteriaOf(p, "training"),
            (M{{{"week1", "set1"}, C::kOcip}, {{"week2", "set1"}, C::kNone}}));
  EXPECT_EQ(CriteriaOf(p, "non_training"),
            (M{{{"week1", "set1"}, C::kNone}, {{"week2", "set1"}, C::kOcip}}));
  EXPECT_EQ(CriteriaOf(p, "control"),
            (M{{{"week1", "set1"}, C::kNone}, {{"week2", "set1"}, C::kNone}}));
}

TEST(Schedule, DemoAssistsOneGroupInSetTwoAndShadowsTheOther) {
  const Protocol p = test::LoadShipped("demo");
  const ParticipantSchedule assisted = BuildSchedule(p, "assisted");
  const ParticipantSchedule unassisted = BuildSchedule(p, "unassisted");
  EXPECT_EQ(assisted.sessions[0].sets[1].assistance.criterion.kind, core::CriterionKind::kMig);
  EXPECT_EQ(unassisted.sessions[0].sets[1].assistance.criterion.kind, core::CriterionKind::kNone);
  ASSERT_TRUE(unassisted.sessions[0].sets[1].assistance.shadow.has_value());
  EXPECT_EQ(unassisted.sessions[0].sets[1].assistance.shadow->kind, core::CriterionKind::kMig);
  for (int set : {0, 2}) {
    EXPECT_EQ(assisted.sessions[0].sets[static_cast<std::size_t>(set)].assistance,
              AssistanceSettings{});
    EXPECT_EQ(unassisted.sessions[0].sets[static_cast<std::size_t>(set)].assistance,
              AssistanceSettings{});
  }
}

TEST(Schedule, UnknownGroupIsAnError) {
  EXPECT_THROW(BuildSchedule(test::LoadShipped("demo"), "nobody"), ScheduleError);
  Protocol no_sessions = test::LoadShipped("demo");
  no_sessions.sessions.clear();
  EXPECT_THROW(BuildSchedule(no_sessions, "assisted"), ScheduleError);
}

// Running the cursor to the end, completing each trial it names, visits every trial once in
// session → set → trial order.
TEST(ResumeCursor, WalksEveryTrialInOrder) {
  const Protocol p = test::LoadShipped("ocip-study");
  const ParticipantSchedule s = BuildSchedule(p, "non_training");
  std::vector<TrialRecord> done;
  std::vector<std::string> visited;
  const base::Date day = base::ParseDate("2026-01-05");
  for (int guard = 0; guard < 1000; ++guard) {
    const ResumeCursor c = NextTrial(s, done, false);
    if (c.state == ResumeCursor::State::kFinished) break;
    ASSERT_EQ(c.state, ResumeCursor::State::kRun);
    EXPECT_EQ(c.attempt, 1);
    visited.push_back(c.slot.session_id + "/" + c.slot.set_id + "/" + std::to_string(c.slot.trial));
    EXPECT_EQ(c.slot.assistance.criterion.kind, c.slot.session_id == "week2"
                                                    ? core::CriterionKind::kOcip
                                                    : core::CriterionKind::kNone);
    done.push_back(
        {c.slot.session_id, c.slot.set_id, c.slot.trial, 1, core::TrialStatus::kComplete, day});
  }
  std::vector<std::string> expected;
  for (const char* session : {"week1", "week2"}) {
    for (int t = 1; t <= 30; ++t)
      expected.push_back(std::string(session) + "/set1/" + std::to_string(t));
  }
  EXPECT_EQ(visited, expected);
}

TEST(ResumeCursor, AfterAnInterruptedSetReRunsTheUnfinishedTrialAsANewAttempt) {
  const Protocol p = test::LoadShipped("mig-study");
  const ParticipantSchedule s = BuildSchedule(p, "training");
  const base::Date day = base::ParseDate("2026-02-01");
  std::vector<TrialRecord> done;
  for (const char* set : {"set1"}) {
    for (int t = 1; t <= 30; ++t)
      done.push_back({"session1", set, t, 1, core::TrialStatus::kComplete, day});
  }
  for (int t = 1; t <= 12; ++t)
    done.push_back({"session1", "set2", t, 1, core::TrialStatus::kComplete, day});
  done.push_back({"session1", "set2", 13, 1, core::TrialStatus::kIncomplete, day});
  const ResumeCursor c = NextTrial(s, done, false);
  ASSERT_EQ(c.state, ResumeCursor::State::kRun);
  EXPECT_EQ(c.slot.set_id, "set2");
  EXPECT_EQ(c.slot.set_number, 2);
  EXPECT_EQ(c.slot.trial, 13);
  EXPECT_EQ(c.attempt, 2);
  EXPECT_EQ(c.slot.assistance.criterion.kind, core::CriterionKind::kMig);
  // The record of attempt 1 stays; completing attempt 2 moves on to trial 14.
  done.push_back({"session1", "set2", 13, 2, core::TrialStatus::kComplete, day});
  const ResumeCursor next = NextTrial(s, done, false);
  EXPECT_EQ(next.slot.trial, 14);
  EXPECT_EQ(next.attempt, 1);
}

TEST(ResumeCursor, AfterAnAbortedTrialReRunsItAsTheNextAttempt) {
  const ParticipantSchedule s = BuildSchedule(test::LoadShipped("demo"), "assisted");
  const base::Date day = base::ParseDate("2026-02-01");
  std::vector<TrialRecord> done = {{"session1", "set1", 1, 1, core::TrialStatus::kComplete, day},
                                   {"session1", "set1", 2, 1, core::TrialStatus::kAborted, day}};
  ResumeCursor c = NextTrial(s, done, false);
  EXPECT_EQ(c.slot.trial, 2);
  EXPECT_EQ(c.attempt, 2);
  done.push_back({"session1", "set1", 2, 2, core::TrialStatus::kAborted, day});
  c = NextTrial(s, done, false);
  EXPECT_EQ(c.slot.trial, 2);
  EXPECT_EQ(c.attempt, 3);
}

TEST(ResumeCursor, AnAttemptStillRunningIsNotCompleteSoItsTrialRunsAgain) {
  const ParticipantSchedule s = BuildSchedule(test::LoadShipped("demo"), "assisted");
  const base::Date day = base::ParseDate("2026-02-01");
  const std::vector<TrialRecord> done = {
      {"session1", "set1", 1, 1, core::TrialStatus::kComplete, day},
      {"session1", "set1", 2, 1, core::TrialStatus::kRunning, day}};
  const ResumeCursor c = NextTrial(s, done, false);
  ASSERT_EQ(c.state, ResumeCursor::State::kRun);
  EXPECT_EQ(c.slot.trial, 2);
  EXPECT_EQ(c.attempt, 2);
}

TEST(ResumeCursor, RecordsThatDoNotFitTheScheduleAreErrors) {
  const ParticipantSchedule s = BuildSchedule(test::LoadShipped("demo"), "assisted");
  const base::Date day = base::ParseDate("2026-02-01");
  const auto error = [&](const std::vector<TrialRecord>& done) {
    try {
      NextTrial(s, done, false);
    } catch (const ScheduleError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error({{"session1", "set4", 1, 1, core::TrialStatus::kComplete, day}}),
            "trial record session1/set4/trial 1: not a trial of the schedule");
  EXPECT_EQ(error({{"session1", "set1", 4, 1, core::TrialStatus::kComplete, day}}),
            "trial record session1/set1/trial 4: not a trial of the schedule");
  EXPECT_EQ(error({{"session1", "set1", 1, 0, core::TrialStatus::kComplete, day}}),
            "trial record session1/set1/trial 1: expected an attempt number >= 1, got 0");
  EXPECT_EQ(error({{"session1", "set1", 1, 1, core::TrialStatus::kAborted, day},
                   {"session1", "set1", 1, 1, core::TrialStatus::kComplete, day}}),
            "trial record session1/set1/trial 1: attempt 1 recorded twice");
  EXPECT_EQ(error({{"session1", "set1", 1, 1, core::TrialStatus::kComplete, day},
                   {"session1", "set1", 1, 2, core::TrialStatus::kComplete, day}}),
            "trial record session1/set1/trial 1: complete twice (attempts 1 and 2)");
  EXPECT_EQ(error({{"session1", "set1", 1, 1, core::TrialStatus::kComplete, day},
                   {"session1", "set1", 1, 2, core::TrialStatus::kAborted, day}}),
            "trial record session1/set1/trial 1: attempt 2 after the complete attempt 1");
}

TEST(ResumeCursor, EverythingCompleteIsFinished) {
  const ParticipantSchedule s = BuildSchedule(test::LoadShipped("demo"), "unassisted");
  std::vector<TrialRecord> done;
  for (const char* set : {"set1", "set2", "set3"}) {
    for (int t = 1; t <= 3; ++t)
      done.push_back(
          {"session1", set, t, 1, core::TrialStatus::kComplete, base::ParseDate("2026-01-01")});
  }
  EXPECT_EQ(NextTrial(s, done, false).state, ResumeCursor::State::kFinished);
}

TEST(SessionWindow, FirstSessionOpensAtEnrolmentLaterOnesFollowTheFirstSessionsDate) {
  const ParticipantSchedule s = BuildSchedule(test::LoadShipped("ocip-study"), "training");
  const base::Date enrolled = base::ParseDate("2026-03-02");
  const std::optional<DueWindow> first = SessionWindow(s, 1, enrolled, std::nullopt);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->earliest, enrolled);
  EXPECT_FALSE(first->latest.has_value());
  EXPECT_FALSE(SessionWindow(s, 2, enrolled, std::nullopt).has_value());
  const std::optional<DueWindow> second =
      SessionWindow(s, 2, enrolled, base::ParseDate("2026-03-05"));
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->earliest, base::ParseDate("2026-03-11"));
  EXPECT_EQ(second->latest, base::ParseDate("2026-03-13"));
  EXPECT_THROW(SessionWindow(s, 3, enrolled, std::nullopt), ScheduleError);
}

ParticipantProgress Progress(const std::string& id, const std::string& group,
                             const char* enrolled) {
  ParticipantProgress p;
  p.participant.id = id;
  p.participant.group_id = group;
  p.participant.enrolled_on = base::ParseDate(enrolled);
  return p;
}

void CompleteSession(ParticipantProgress& p, const std::string& session, const char* date) {
  for (int t = 1; t <= 30; ++t) {
    p.trials.push_back(
        {session, "set1", t, 1, core::TrialStatus::kComplete, base::ParseDate(date)});
  }
}

TEST(DueOn, ListsTheNextSessionOfEveryActiveParticipantWhoseWindowHasOpened) {
  const Protocol p = test::LoadShipped("ocip-study");
  std::vector<ParticipantProgress> all;
  all.push_back(Progress("P1", "training", "2026-04-01"));  // Session 1 due since enrolment.
  all.push_back(Progress("P2", "control", "2026-04-01"));   // Session 2 window 04-08..04-10.
  CompleteSession(all.back(), "week1", "2026-04-02");
  all.push_back(Progress("P3", "non_training", "2026-03-01"));  // Window passed: overdue.
  CompleteSession(all.back(), "week1", "2026-03-01");
  all.push_back(Progress("P4", "training", "2026-04-01"));  // Finished.
  CompleteSession(all.back(), "week1", "2026-04-01");
  CompleteSession(all.back(), "week2", "2026-04-08");
  all.push_back(Progress("P5", "training", "2026-04-01"));  // Withdrawn.
  all.back().participant.withdrawal = Withdrawal{base::ParseDate("2026-04-03"), "ill"};
  all.push_back(Progress("P6", "control", "2026-04-05"));  // Session 2 not open until 04-12.
  CompleteSession(all.back(), "week1", "2026-04-06");
  all.push_back(Progress("P0", "control", "2026-04-01"));  // Session 2 started, interrupted.
  CompleteSession(all.back(), "week1", "2026-04-01");
  all.back().trials.push_back(
      {"week2", "set1", 1, 1, core::TrialStatus::kAborted, base::ParseDate("2026-04-08")});

  const std::vector<DueSession> due = DueOn(p, all, base::ParseDate("2026-04-08"));
  ASSERT_EQ(due.size(), 4u);
  EXPECT_EQ(due[0].participant_id, "P0");
  EXPECT_EQ(due[0].session_id, "week2");
  EXPECT_TRUE(due[0].started);
  EXPECT_FALSE(due[0].overdue);
  EXPECT_EQ(due[1].participant_id, "P1");
  EXPECT_EQ(due[1].session_number, 1);
  EXPECT_FALSE(due[1].window.latest.has_value());
  EXPECT_FALSE(due[1].started);
  EXPECT_EQ(due[2].participant_id, "P2");
  EXPECT_EQ(due[2].window.earliest, base::ParseDate("2026-04-08"));
  EXPECT_EQ(due[2].window.latest, base::ParseDate("2026-04-10"));
  EXPECT_FALSE(due[2].overdue);
  EXPECT_EQ(due[3].participant_id, "P3");
  EXPECT_TRUE(due[3].overdue);

  // The day before, P2's window is not open yet; P5 was not yet withdrawn.
  std::vector<std::string> before;
  for (const DueSession& d : DueOn(p, all, base::ParseDate("2026-04-02")))
    before.push_back(d.participant_id);
  EXPECT_EQ(before, (std::vector<std::string>{"P1", "P3", "P5"}));
}

}  // namespace
}  // namespace hsc::protocols
