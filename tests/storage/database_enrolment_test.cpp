// Tests of storage/database_enrolment.cpp: studies, allocation import, reveal at enrolment,
// withdrawal.
#include <gtest/gtest.h>

#include <stdexcept>

#include "hsc/base/sha256.hpp"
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
