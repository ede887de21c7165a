#include "hsc/storage/database.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hsc/storage/schema.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"
#include "test_util.hpp"

namespace hsc::storage {
namespace {

namespace fs = std::filesystem;
using namespace hsc::storage::testing;
using hsc::test::TempDir;

TEST(Database, NewFileGetsCurrentSchemaWalFullSyncAndForeignKeys) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.schema_version(), kSchemaVersion);
  EXPECT_EQ(RawQuery(dir / "hsc.db", "PRAGMA user_version"), std::to_string(kSchemaVersion));
  EXPECT_EQ(RawQuery(dir / "hsc.db", "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(db.connection().QueryInt("PRAGMA synchronous"), 2);  // FULL
  EXPECT_EQ(db.connection().QueryInt("PRAGMA foreign_keys"), 1);
  EXPECT_EQ(db.IntegrityCheck(), std::vector<std::string>{"ok"});
}

TEST(Database, DirectoryAsPathIsRefusedBeforeAnything) {
  TempDir dir("hsc-storage");
  fs::create_directory(dir / "hsc.db");
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened a directory";
  } catch (const StorageError& e) {
    ExpectMessageHas(e, "is a directory");
    ExpectMessageHas(e, (dir / "hsc.db").string());
  }
}

TEST(Database, MissingDirectoryIsRefused) {
  TempDir dir("hsc-storage");
  try {
    Database::Open(dir / "nowhere" / "hsc.db");
    FAIL() << "opened in a missing directory";
  } catch (const StorageError& e) {
    ExpectMessageHas(e, "does not exist");
  }
  EXPECT_FALSE(fs::exists(dir / "nowhere"));
}

TEST(Database, UnwritableDirectoryIsRefused) {
  // /proc refuses new files even to root; a chmod-ed directory refuses everyone else.
  TempDir dir("hsc-storage");
  fs::path path = "/proc/hsc-storage-test.db";
  if (geteuid() != 0) {
    fs::create_directory(dir / "ro");
    chmod((dir / "ro").c_str(), 0555);
    path = dir / "ro" / "hsc.db";
  }
  try {
    Database::Open(path);
    FAIL() << "opened " << path;
  } catch (const StorageError& e) {
    ExpectMessageHas(e, path.string());
  }
  EXPECT_FALSE(fs::exists(path));
  if (geteuid() != 0) chmod((dir / "ro").c_str(), 0755);
}

TEST(Database, FileThatIsNotADatabaseIsRefusedAndLeftUntouched) {
  TempDir dir("hsc-storage");
  const std::string text = "participant,notes\nP001,do not lose this\n";
  std::ofstream(dir / "hsc.db", std::ios::binary) << text;
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened a text file";
  } catch (const NotADatabaseError& e) {
    ExpectMessageHas(e, "not an SQLite database");
    ExpectMessageHas(e, "untouched");
  }
  EXPECT_EQ(ReadBytes(dir / "hsc.db"), text);
  EXPECT_FALSE(fs::exists(dir / "hsc.db-wal"));
}

TEST(Database, CorruptDatabaseIsRefusedAndLeftUntouched) {
  TempDir dir("hsc-storage");
  {
    Database db = Database::Open(dir / "hsc.db");
    const StudyRecord study = MakeStudy(db);
    for (int i = 0; i < 40; ++i) MakeParticipant(db, study.id, "P" + std::to_string(100 + i));
    db.connection().Exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  // Keep the header and the schema page; scribble over the pages of the tables.
  std::string bytes = ReadBytes(dir / "hsc.db");
  ASSERT_GT(bytes.size(), 8192u);
  for (std::size_t i = 4096 + 16; i < bytes.size(); i += 7) bytes[i] = static_cast<char>(0xA5);
  std::ofstream(dir / "hsc.db", std::ios::binary | std::ios::trunc) << bytes;
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened a corrupt database";
  } catch (const NotADatabaseError& e) {
    ExpectMessageHas(e, (dir / "hsc.db").string());
    ExpectMessageHas(e, "untouched");
  }
  EXPECT_EQ(ReadBytes(dir / "hsc.db"), bytes);
}

TEST(Database, NewerSchemaIsRefusedNamingBothVersions) {
  TempDir dir("hsc-storage");
  { Database db = Database::Open(dir / "hsc.db"); }
  {
    Connection raw(dir / "hsc.db", false);
    raw.Exec("PRAGMA user_version = " + std::to_string(kSchemaVersion + 5));
  }
  const std::string before = ReadBytes(dir / "hsc.db");
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened a newer schema";
  } catch (const SchemaTooNewError& e) {
    EXPECT_EQ(e.found(), kSchemaVersion + 5);
    EXPECT_EQ(e.supported(), kSchemaVersion);
    ExpectMessageHas(e, "version " + std::to_string(kSchemaVersion + 5));
    ExpectMessageHas(e, "version " + std::to_string(kSchemaVersion));
  }
  EXPECT_EQ(ReadBytes(dir / "hsc.db"), before);
}

TEST(DatabaseFaults, AnotherProgramsSqliteFileIsRefusedAndLeftUntouched) {
  TempDir dir("hsc-storage");
  {
    Connection raw(dir / "other.sqlite", true);
    raw.Exec("CREATE TABLE invoices (id INTEGER PRIMARY KEY, amount REAL)");
    raw.Exec("INSERT INTO invoices (amount) VALUES (12.5)");
  }
  const std::string before = ReadBytes(dir / "other.sqlite");
  try {
    Database::Open(dir / "other.sqlite");
    FAIL() << "opened another program's database";
  } catch (const NotADatabaseError& e) {
    ExpectMessageHas(e, "not a station's");
    ExpectMessageHas(e, "invoices");
    ExpectMessageHas(e, "untouched");
  }
  EXPECT_EQ(ReadBytes(dir / "other.sqlite"), before);
  EXPECT_FALSE(fs::exists(dir / "other.sqlite-wal"));
}

TEST(DatabaseFaults, AVersionedFileWithoutTheStationsTablesIsRefused) {
  TempDir dir("hsc-storage");
  {
    Connection raw(dir / "other.sqlite", true);
    raw.Exec("CREATE TABLE studies (id INTEGER PRIMARY KEY)");
    raw.Exec("PRAGMA user_version = 1");
  }
  EXPECT_THROW(Database::Open(dir / "other.sqlite"), NotADatabaseError);
}

TEST(Database, AnEmptySqliteFileBecomesAStationDatabase) {
  TempDir dir("hsc-storage");
  { Connection raw(dir / "empty.sqlite", true); }
  Database db = Database::Open(dir / "empty.sqlite");
  EXPECT_EQ(db.schema_version(), kSchemaVersion);
}

TEST(Database, SecondOpenInTheSameProgramIsInUse) {
  TempDir dir("hsc-storage");
  Database first = Database::Open(dir / "hsc.db", {.program = "hsc session run"});
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened twice";
  } catch (const DatabaseInUseError& e) {
    ExpectMessageHas(e, "in use by pid " + std::to_string(getpid()));
    ExpectMessageHas(e, "hsc session run");
  }
}

}  // namespace
}  // namespace hsc::storage
