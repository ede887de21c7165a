#include "hsc/storage/sqlite_connection.hpp"

#include <gtest/gtest.h>

#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::storage {
namespace {

using hsc::test::TempDir;

TEST(SqliteConnection, ErrorsNameTheFileAndTheStatement) {
  TempDir dir("hsc-storage");
  Connection c(dir / "x.db", true);
  try {
    c.Exec("SELECT * FROM no_such_table");
    FAIL();
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "x.db").string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no_such_table"), std::string::npos);
  }
  EXPECT_THROW(Connection(dir / "missing.db", false), StorageError);
}

TEST(SqliteConnection, UncommittedTransactionRollsBack) {
  TempDir dir("hsc-storage");
  Connection c(dir / "x.db", true);
  c.Exec("CREATE TABLE t (v INTEGER)");
  {
    Transaction transaction(c);
    c.Exec("INSERT INTO t VALUES (1)");
  }
  EXPECT_EQ(c.QueryInt("SELECT count(*) FROM t"), 0);
  {
    Transaction transaction(c);
    c.Exec("INSERT INTO t VALUES (2)");
    transaction.Commit();
  }
  EXPECT_EQ(c.QueryInt("SELECT sum(v) FROM t"), 2);
}

TEST(SqliteConnection, BindsAndReadsEveryKind) {
  TempDir dir("hsc-storage");
  Connection c(dir / "x.db", true);
  c.Exec("CREATE TABLE t (i INTEGER, r REAL, s TEXT, b BLOB, n REAL)");
  Statement insert(c, "INSERT INTO t VALUES (?, ?, ?, ?, ?)");
  const std::vector<std::uint8_t> blob = {0, 1, 255};
  insert.Bind(1, std::int64_t{1} << 40)
      .Bind(2, 0.1)
      .Bind(3, std::string("a\0b", 3))
      .BindBlob(4, blob)
      .Bind(5, std::optional<double>());
  insert.Run();
  Statement select(c, "SELECT i, r, s, b, n FROM t");
  ASSERT_TRUE(select.Step());
  EXPECT_EQ(select.Int(0), std::int64_t{1} << 40);
  EXPECT_EQ(select.Real(1), 0.1);
  EXPECT_EQ(select.Text(2), std::string("a\0b", 3));
  EXPECT_EQ(select.Blob(3), blob);
  EXPECT_FALSE(select.OptionalReal(4));
  EXPECT_FALSE(select.Step());
}

}  // namespace
}  // namespace hsc::storage
