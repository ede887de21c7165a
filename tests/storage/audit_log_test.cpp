#include "hsc/storage/audit_log.hpp"

#include <gtest/gtest.h>

#include "hsc/storage/database.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::storage {
namespace {

using hsc::test::TempDir;

TEST(AuditLog, EventsAreAppendedInOrderWithUtcTimeAndFilters) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  AuditEvent note;
  note.who = "operator:jd";
  note.what = "note";
  note.why = "participant reported fatigue, \"mild\"";
  note.session_id = 7;
  const std::int64_t first = db.AppendEvent(note);
  AuditEvent override_event;
  override_event.who = "operator:jd";
  override_event.what = "schedule override";
  override_event.why = "session 2 outside its window by one day";
  override_event.participant_id = 3;
  override_event.details_json = R"({"days_late": 1})";
  const std::int64_t second = db.AppendEvent(override_event);
  EXPECT_LT(first, second);
  const auto all = db.ListEvents();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].why, note.why);
  EXPECT_NE(all[0].at, UtcTime{});
  EXPECT_EQ(all[1].details_json, R"({"days_late":1})");
  EXPECT_EQ(db.ListEvents({.session_id = 7}).size(), 1u);
  EXPECT_EQ(db.ListEvents({.what = "schedule override"}).front().participant_id, 3);
}

TEST(AuditLog, UpdateAndDeleteAreRefusedByTheDatabaseItself) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  AuditEvent e;
  e.who = "operator:jd";
  e.what = "note";
  db.AppendEvent(e);
  // Straight SQL, as any tool on the clinic PC could send it.
  Connection raw(dir / "hsc.db", false);
  try {
    raw.Exec("UPDATE events SET why = 'rewritten'");
    FAIL() << "UPDATE was allowed";
  } catch (const StorageError& error) {
    EXPECT_NE(std::string(error.what()).find("append-only"), std::string::npos) << error.what();
  }
  EXPECT_THROW(raw.Exec("DELETE FROM events"), StorageError);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM events WHERE why = ''"), 1);
}

TEST(AuditLog, EventWithoutAuthorOrKindIsRefused) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  AuditEvent e;
  e.what = "note";
  EXPECT_THROW(db.AppendEvent(e), std::invalid_argument);
  e.who = "op";
  e.what = "";
  EXPECT_THROW(db.AppendEvent(e), std::invalid_argument);
  e.what = "note";
  e.details_json = "[1, 2]";
  EXPECT_THROW(db.AppendEvent(e), std::invalid_argument);
  EXPECT_TRUE(db.ListEvents().empty());
}

}  // namespace
}  // namespace hsc::storage
