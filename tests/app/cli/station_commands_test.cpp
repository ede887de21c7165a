#include "hsc/app/cli/station_commands.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hsc/app/cli/station.hpp"
#include "hsc/storage/database.hpp"
#include "station_fixture.hpp"

namespace hsc::app {
namespace {

using test::Station;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(StationCommands, TheAllocationTableHasNoSeedAndIsNeverOverwritten) {
  Station station;
  const std::string table = Slurp(station.table);
  EXPECT_EQ(table.rfind("protocol_id,stratum,position,block,block_size,group\n", 0), 0u);
  EXPECT_EQ(table.find("seed"), std::string::npos);
  std::ostringstream out;
  EXPECT_THROW(RunAllocationGenerate(test::DemoAllocation(8, station.table), out), CommandError);
  EXPECT_EQ(Slurp(station.table), table);
}

TEST(StationCommands, TwoEnrolmentsOfOneStratumLandInDifferentGroupsWithBlocksOfTwo) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  RunEnroll(station.Candidate("P02"), out);
  storage::Database db = OpenStation(station.db, "test");
  const StudyContext study = LoadStudy(db, "");
  const auto p1 = db.FindParticipant(study.study.id, "P01");
  const auto p2 = db.FindParticipant(study.study.id, "P02");
  ASSERT_TRUE(p1 && p2);
  EXPECT_NE(p1->group_code, p2->group_code);
  EXPECT_EQ(p1->age_band, "30-39") << "the exact age is never stored";
  // The demo protocol unblinds the operator, so the group is printed.
  EXPECT_NE(out.str().find("group " + p1->group_code), std::string::npos);
}

TEST(StationCommands, AnIneligibleCandidateIsRefusedWithEveryFailedCriterionAndNothingRevealed) {
  Station station;
  EnrollOptions candidate = station.Candidate("P09");
  candidate.age = 61;
  candidate.handedness = "left";
  candidate.consent_version = "an-old-form";
  std::ostringstream out;
  try {
    RunEnroll(candidate, out);
    FAIL() << "an ineligible candidate was enrolled";
  } catch (const CommandError& e) {
    const std::string text = e.what();
    EXPECT_NE(text.find("age"), std::string::npos) << text;
    EXPECT_NE(text.find("dominant_hand"), std::string::npos) << text;
    EXPECT_NE(text.find("consent"), std::string::npos) << text;
    EXPECT_NE(text.find("nothing was allocated"), std::string::npos) << text;
  }
  {
    storage::Database db = OpenStation(station.db, "test");
    EXPECT_FALSE(db.FindParticipant(LoadStudy(db, "").study.id, "P09").has_value());
  }
  // The row the refusal did not reveal still goes to the next eligible participant.
  RunEnroll(station.Candidate("P10"), out);
  storage::Database db = OpenStation(station.db, "test");
  EXPECT_TRUE(db.FindParticipant(LoadStudy(db, "").study.id, "P10").has_value());
}

TEST(StationCommands, ADuplicateEnrolmentAndRunningOutOfRowsAreClearErrors) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  EXPECT_THROW(RunEnroll(station.Candidate("P01"), out), CommandError);
  RunEnroll(station.Candidate("P02"), out);
  try {
    RunEnroll(station.Candidate("P03"), out);
    FAIL() << "a third participant was allocated from a table of two rows";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("exhausted"), std::string::npos) << e.what();
  }
}

TEST(StationCommands, WithdrawalNeedsAReasonAndIsRecorded) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  EXPECT_THROW(RunWithdraw(station.db, "", "P01", "", "op", out), CommandError);
  RunWithdraw(station.db, "", "P01", "moved away", "op", out);
  storage::Database db = OpenStation(station.db, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
  ASSERT_TRUE(p.has_value());
  EXPECT_TRUE(p->withdrawn_at.has_value());
  EXPECT_EQ(p->withdrawal_reason, "moved away");
  EXPECT_THROW(RunWithdraw(station.db, "", "P01", "again", "op", out), std::exception);
}

TEST(StationCommands, TheScheduleListsAFreshParticipantsFirstSessionAsDue) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  std::ostringstream schedule;
  RunSchedule(station.db, "", schedule);
  EXPECT_NE(schedule.str().find("P01  session 1"), std::string::npos) << schedule.str();
}

TEST(StationCommands, TheScheduleSaysOfEachNextSessionWhetherItsWindowIsOpenOnTheDay) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  RunEnroll(station.Candidate("P02"), out);
  RunWithdraw(station.db, "", "P02", "moved away", "op", out);
  storage::Database db = OpenStation(station.db, "test");
  const base::Date today = Today();
  const std::vector<ScheduleEntry> entries = ListSchedule(db, today);
  ASSERT_EQ(entries.size(), 1u) << "a withdrawn participant has nothing to come";
  EXPECT_EQ(entries[0].participant_code, "P01");
  EXPECT_EQ(entries[0].study_code, "demo");
  EXPECT_EQ(entries[0].session_number, 1);
  EXPECT_EQ(entries[0].session_count, 1);
  EXPECT_EQ(entries[0].status, DueStatus::kDue);
  EXPECT_FALSE(entries[0].interrupted);
  EXPECT_EQ(entries[0].window.earliest, today) << "the first session is due from enrolment on";
  EXPECT_FALSE(entries[0].window.latest.has_value());
  const std::vector<ScheduleEntry> before = ListSchedule(db, today - std::chrono::days(1));
  ASSERT_EQ(before.size(), 1u);
  EXPECT_EQ(before[0].status, DueStatus::kNotYet);
}

TEST(StationCommands, AStudyFromABadAllocationTableIsRefusedAndNothingIsWritten) {
  hsc::test::TempDir dir("hsc-app-bad-table");
  const std::string db = (dir / "hsc.db").string();
  std::ostringstream out;
  RunInit(db, out);
  const std::string table = (dir / "table.csv").string();
  std::ofstream(table) << "protocol_id,stratum,position,block,block_size,group\n"
                          "demo,all,1,1,2,assisted\ndemo,all,2,1,2,assisted\n";
  StudyCreateOptions study;
  study.db_path = db;
  study.protocol_path = test::DemoProtocol();
  study.allocation_path = table;
  EXPECT_ANY_THROW(RunStudyCreate(study, out));
  storage::Database station = OpenStation(db, "test");
  EXPECT_TRUE(station.ListStudies().empty());
}

// What a refused command must leave as it was: the studies, the audit log and the database
// file's logical content.
struct StationContent {
  std::size_t studies = 0;
  std::size_t events = 0;
  bool operator==(const StationContent&) const = default;
};

StationContent ContentOf(const std::string& db_path) {
  storage::Database db = OpenStation(db_path, "test");
  return {db.ListStudies().size(), db.ListEvents().size()};
}

std::string ReplaceOnce(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(StationCommands, AMalformedProtocolIsRefusedNamingTheFileAndTheProblemAndNothingIsWritten) {
  hsc::test::TempDir dir("hsc-app-bad-protocol");
  const std::string db = (dir / "hsc.db").string();
  std::ostringstream out;
  RunInit(db, out);
  // A good table, generated from the good protocol.
  const std::string table = (dir / "table.csv").string();
  const AllocationOptions allocation = test::DemoAllocation(3, table);
  RunAllocationGenerate(allocation, out);
  const StationContent before = ContentOf(db);
  const std::string good = Slurp(test::DemoProtocol());
  ASSERT_NE(good.find("\"trial_duration_s\": 30.0"), std::string::npos);
  struct Case {
    std::string name;
    std::string text;
    std::string problem;  // expected in the message besides the file name
  };
  const std::vector<Case> cases = {
      {"truncated.json", good.substr(0, good.size() / 2), "JSON"},
      {"not-an-object.json", "[1, 2, 3]\n", "object"},
      {"wrong-type.json",
       ReplaceOnce(good, "\"trial_duration_s\": 30.0", "\"trial_duration_s\": \"thirty\""),
       "/timing/trial_duration_s"},
      {"out-of-range.json",
       ReplaceOnce(good, "\"trial_duration_s\": 30.0", "\"trial_duration_s\": -5"),
       "/timing/trial_duration_s"},
      // The spelling files used before the format took core's: only a stored study may keep it.
      {"retired-spelling.json",
       ReplaceOnce(good, "\"rms_variant\": \"angle-only\"", "\"rms_variant\": \"angle\""),
       "/metrics/rms_variant: expected one of angle-only, full-state, got \"angle\""},
  };
  for (const Case& c : cases) {
    const std::string path = (dir / c.name).string();
    std::ofstream(path) << c.text;
    StudyCreateOptions study;
    study.db_path = db;
    study.protocol_path = path;
    study.allocation_path = table;
    try {
      RunStudyCreate(study, out);
      ADD_FAILURE() << c.name << " created a study";
    } catch (const std::exception& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << "names the file: " << what;
      EXPECT_NE(what.find(c.problem), std::string::npos) << "names the problem: " << what;
    }
    // Nor does the statistician's tool write a table from it.
    AllocationOptions from_bad = allocation;
    from_bad.protocol_path = path;
    from_bad.out_path = (dir / ("table-from-" + c.name + ".csv")).string();
    try {
      RunAllocationGenerate(from_bad, out);
      ADD_FAILURE() << c.name << " gave an allocation table";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(from_bad.out_path)) << c.name;
  }
  EXPECT_EQ(ContentOf(db), before) << "no study and no audit event from a refused protocol";
}

TEST(StationCommands, AMalformedAllocationCsvIsRefusedNamingTheFileAndTheLineAndNothingIsWritten) {
  hsc::test::TempDir dir("hsc-app-bad-csv");
  const std::string db = (dir / "hsc.db").string();
  std::ostringstream out;
  RunInit(db, out);
  const std::string good_path = (dir / "good.csv").string();
  RunAllocationGenerate(test::DemoAllocation(5, good_path), out);
  const std::string good = Slurp(good_path);
  const std::size_t first_row_end = good.find('\n', good.find('\n') + 1);
  ASSERT_NE(first_row_end, std::string::npos);
  const std::string header = good.substr(0, good.find('\n') + 1);
  const std::string rows = good.substr(header.size());
  const StationContent before = ContentOf(db);
  struct Case {
    std::string name;
    std::string text;
    std::string problem;  // expected in the message besides the file name
  };
  const std::vector<Case> cases = {
      {"empty.csv", "", ""},
      {"wrong-header.csv", "protocol,stratum,pos,block,size,arm\n" + rows, ":1"},
      {"short-row.csv", header + "demo,all,1\n" + rows, ":2"},
      {"bad-position.csv", header + ReplaceOnce(rows, ",1,1,", ",one,1,"), ":2"},
      {"unknown-group.csv",
       header + ReplaceOnce(ReplaceOnce(rows, "assisted", "placebo"), "unassisted", "placebo"),
       "placebo"},
  };
  for (const Case& c : cases) {
    const std::string path = (dir / c.name).string();
    std::ofstream(path) << c.text;
    StudyCreateOptions study;
    study.db_path = db;
    study.protocol_path = test::DemoProtocol();
    study.allocation_path = path;
    try {
      RunStudyCreate(study, out);
      ADD_FAILURE() << c.name << " created a study";
    } catch (const std::exception& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << "names the file: " << what;
      EXPECT_NE(what.find(c.problem), std::string::npos) << "names the problem: " << what;
    }
  }
  EXPECT_EQ(ContentOf(db), before) << "no study, no rows and no audit event from a refused table";
  // The good table still goes in afterwards: nothing was left half-imported.
  StudyCreateOptions study;
  study.db_path = db;
  study.protocol_path = test::DemoProtocol();
  study.allocation_path = good_path;
  EXPECT_EQ(RunStudyCreate(study, out), 0);
  EXPECT_EQ(ContentOf(db).studies, 1u);
}

TEST(StationCommands, CommandsOnAMissingDatabaseDoNotCreateOne) {
  hsc::test::TempDir dir("hsc-app-missing");
  const std::string db = (dir / "nothing-here.db").string();
  std::ostringstream out;
  EXPECT_ANY_THROW(RunSchedule(db, "", out));
  EXPECT_FALSE(std::filesystem::exists(db));
}

TEST(StationCommands, NotesGoToTheAuditLog) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  RunNote(station.db, "", "P01", "fatigue in set 3", "jd", out);
  storage::Database db = OpenStation(station.db, "test");
  int notes = 0;
  for (const storage::AuditEvent& e : db.ListEvents()) {
    if (e.what == "note" && e.why == "fatigue in set 3" && e.who == "operator:jd") ++notes;
  }
  EXPECT_EQ(notes, 1);
}

}  // namespace
}  // namespace hsc::app
