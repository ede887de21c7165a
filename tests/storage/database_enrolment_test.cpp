// Tests of storage/database_enrolment.cpp: studies, allocation import, reveal at enrolment,
// withdrawal.
#include <gtest/gtest.h>

#include <stdexcept>

#include "hsc/base/sha256.hpp"
#include "hsc/base/utc_time.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"
#include "test_util.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;
using hsc::test::TempDir;

TEST(Database, EnrolmentRevealsExactlyTheNextRowOfTheStratumAndAuditsIt) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  StudyRecord study;
  study.code = "s1";
  study.title = "t";
  study.protocol_json = R"({"a": 1})";
  study = db.CreateStudy(study, {"test", ""});
  EXPECT_EQ(study.protocol_sha256, base::Sha256Hex(R"({"a": 1})"));
  const std::vector<AllocationRow> rows = {{"F", 2, "control"},
                                           {"F", 1, "training"},
                                           {"M", 1, "control"},
                                           {"F", 3, "training"},
                                           {"M", 2, "training"}};
  db.ImportAllocationTable(study.id, rows, std::string(64, 'a'), {"statistician", ""});
  auto enrol = [&](const std::string& code, const std::string& stratum) {
    return MakeParticipant(db, study.id, code, stratum).group_code;
  };
  EXPECT_EQ(enrol("P1", "F"), "training");  // sequence 1 of F
  EXPECT_EQ(enrol("P2", "M"), "control");   // sequence 1 of M
  EXPECT_EQ(enrol("P3", "F"), "control");   // sequence 2 of F
  // Exactly the revealed rows carry a participant; the rest stay unrevealed.
  EXPECT_EQ(
      RawQuery(dir / "hsc.db", "SELECT count(*) FROM allocations WHERE participant_id IS NOT NULL"),
      "3");
  EXPECT_EQ(RawQuery(dir / "hsc.db",
                     "SELECT group_concat(stratum || sequence) FROM (SELECT * FROM allocations "
                     "WHERE participant_id IS NULL ORDER BY stratum, sequence)"),
            "F3,M2");
  const auto reveals = db.ListEvents({.study_id = study.id, .what = "allocation reveal"});
  ASSERT_EQ(reveals.size(), 3u);
  EXPECT_NE(reveals[2].details_json.find("\"sequence\":2"), std::string::npos);
  EXPECT_EQ(db.ListEvents({.what = "consent"}).size(), 3u);
  EXPECT_EQ(db.ListEvents({.what = "enrolment"}).size(), 3u);
  enrol("P4", "F");
  EXPECT_THROW(enrol("P5", "F"), StorageError);  // stratum F exhausted
  EXPECT_FALSE(db.FindParticipant(study.id, "P5"));
  EXPECT_THROW(enrol("P1", "M"), std::invalid_argument);  // code used
  EXPECT_THROW(db.ImportAllocationTable(study.id, rows, std::string(64, 'b'), {"x", ""}),
               std::invalid_argument);
  // A revealed row is permanent even to a direct SQL UPDATE.
  EXPECT_THROW(db.connection().Exec(
                   "UPDATE allocations SET group_code = 'x' WHERE participant_id IS NOT NULL"),
               StorageError);
  EXPECT_THROW(db.connection().Exec("DELETE FROM allocations"), StorageError);
}

// Every field of a study and of a participant comes back from each read as it was written, each
// field a value of its own so that two columns read in each other's place would show.
TEST(Database, EveryFieldOfAStudyAndAParticipantIsReadBackAsWritten) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  MakeStudy(db, "another-study");  // so that the study's id is not the participant's
  StudyRecord study;
  study.code = "study-code";
  study.title = "the title";
  study.protocol_json = R"({"protocol": true})";
  study.created_at = base::ParseUtc("2026-01-05T08:00:00.125Z");
  const StudyRecord created = db.CreateStudy(study, {"test", ""});
  db.ImportAllocationTable(created.id, std::vector<AllocationRow>{{"sex=F", 1, "training"}},
                           std::string(64, 'c'), {"statistician", ""});
  for (const StudyRecord& read : {*db.FindStudy("study-code"), db.ListStudies().at(1)}) {
    EXPECT_EQ(read.id, created.id);
    EXPECT_EQ(read.code, "study-code");
    EXPECT_EQ(read.title, "the title");
    EXPECT_EQ(read.protocol_json, R"({"protocol": true})");
    EXPECT_EQ(read.protocol_sha256, base::Sha256Hex(R"({"protocol": true})"));
    EXPECT_EQ(read.allocation_sha256, std::string(64, 'c'));
    EXPECT_EQ(read.created_at, base::ParseUtc("2026-01-05T08:00:00.125Z"));
  }

  ParticipantRecord p;
  p.study_id = created.id;
  p.code = "P-07";
  p.sex = "X";
  p.age_band = "30-39";
  p.handedness = "left";
  p.stratum = "sex=F";
  p.consent_version = "consent-v3";
  p.consent_at = base::ParseUtc("2026-01-05T09:00:00.250Z");
  p.synthetic_skill = 0.375;
  p.enrolled_at = base::ParseUtc("2026-01-05T09:30:00.500Z");
  const ParticipantRecord enrolled = db.EnrolParticipant(p, {"operator:test", ""});
  db.WithdrawParticipant(enrolled.id, base::ParseUtc("2026-02-01T10:00:00.750Z"), "moved away",
                         {"operator:test", ""});
  ASSERT_NE(enrolled.id, created.id);
  for (const ParticipantRecord& read :
       {*db.FindParticipant(created.id, "P-07"), db.ListParticipants(created.id).at(0)}) {
    EXPECT_EQ(read.id, enrolled.id);
    EXPECT_EQ(read.study_id, created.id);
    EXPECT_EQ(read.code, "P-07");
    EXPECT_EQ(read.sex, "X");
    EXPECT_EQ(read.age_band, "30-39");
    EXPECT_EQ(read.handedness, "left");
    EXPECT_EQ(read.stratum, "sex=F");
    EXPECT_EQ(read.group_code, "training");
    EXPECT_EQ(read.consent_version, "consent-v3");
    EXPECT_EQ(read.consent_at, base::ParseUtc("2026-01-05T09:00:00.250Z"));
    EXPECT_EQ(read.withdrawn_at, base::ParseUtc("2026-02-01T10:00:00.750Z"));
    EXPECT_EQ(read.withdrawal_reason, "moved away");
    EXPECT_EQ(read.synthetic_skill, 0.375);
    EXPECT_EQ(read.enrolled_at, base::ParseUtc("2026-01-05T09:30:00.500Z"));
  }
}

// The enrolment's three events each name the study and the new participant, at its own time.
TEST(Database, EachEnrolmentEventNamesTheStudyAndTheParticipantAtItsTime) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  MakeParticipant(db, study.id, "P-00");  // so that the participant's id is not the study's
  ParticipantRecord p;
  p.study_id = study.id;
  p.code = "P-08";
  p.stratum = "all";
  p.consent_version = "v2";
  p.consent_at = base::ParseUtc("2026-01-05T09:00:00.000Z");
  p.enrolled_at = base::ParseUtc("2026-01-05T09:30:00.000Z");
  const ParticipantRecord enrolled = db.EnrolParticipant(p, {"operator:test", "eligible"});
  ASSERT_NE(enrolled.id, study.id);
  const auto events = db.ListEvents({.participant_id = enrolled.id});
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].what, "enrolment");
  EXPECT_EQ(events[0].at, p.enrolled_at);
  EXPECT_EQ(events[0].details_json, R"({"code":"P-08","stratum":"all"})");
  EXPECT_EQ(events[1].what, "consent");
  EXPECT_EQ(events[1].at, p.consent_at);
  EXPECT_EQ(events[1].details_json, R"({"version":"v2"})");
  EXPECT_EQ(events[2].what, "allocation reveal");
  EXPECT_EQ(events[2].details_json, R"({"group":"training","sequence":2,"stratum":"all"})");
  for (const AuditEvent& e : events) {
    EXPECT_EQ(e.who, "operator:test") << e.what;
    EXPECT_EQ(e.why, "eligible") << e.what;
    EXPECT_EQ(e.study_id, study.id) << e.what;
    EXPECT_EQ(e.participant_id, enrolled.id) << e.what;
  }
}

TEST(Database, WithdrawalIsKeptAuditedAndBlocksNewSessions) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  const ParticipantRecord p = MakeParticipant(db, study.id, "P001");
  EXPECT_THROW(db.WithdrawParticipant(p.id, {}, "", {"op", ""}), std::invalid_argument);
  db.WithdrawParticipant(p.id, {}, "participant's wish", {"op", ""});
  const auto stored = db.FindParticipant(study.id, "P001");
  ASSERT_TRUE(stored);
  EXPECT_TRUE(stored->withdrawn_at);
  EXPECT_EQ(stored->withdrawal_reason, "participant's wish");
  EXPECT_EQ(db.ListEvents({.participant_id = p.id, .what = "withdrawal"}).size(), 1u);
  EXPECT_THROW(MakeSession(db, p.id), StorageError);
  EXPECT_THROW(db.WithdrawParticipant(p.id, {}, "again", {"op", ""}), StorageError);
}

}  // namespace
}  // namespace hsc::storage
