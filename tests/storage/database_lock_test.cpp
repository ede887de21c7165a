#include "hsc/storage/database_lock.hpp"

#include <gtest/gtest.h>

#include "hsc/storage/database.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::storage {
namespace {

using hsc::test::ChildProcess;
using hsc::test::TempDir;

TEST(DatabaseLock, SecondProgramIsToldWhoHoldsTheDatabase) {
  TempDir dir("hsc-storage");
  const auto path = dir / "hsc.db";
  auto holder = ChildProcess::Start({HSC_STORAGE_PROBE, "hold", path.string()});
  ASSERT_TRUE(holder->WaitForLine("holding", std::chrono::seconds(10))) << holder->Output();
  try {
    Database::Open(path);
    FAIL() << "opened a database another program holds";
  } catch (const DatabaseInUseError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("in use by pid " + std::to_string(holder->pid())), std::string::npos)
        << message;
    EXPECT_NE(message.find("storage_probe"), std::string::npos) << message;
  }
  holder->Stop();
  // The kernel released the lock with the process: no stale lock to clear by hand.
  EXPECT_NO_THROW(Database::Open(path));
}

TEST(DatabaseLock, LockIsReleasedWithTheObject) {
  TempDir dir("hsc-storage");
  { DatabaseLock lock(dir / "hsc.db", "first"); }
  DatabaseLock again(dir / "hsc.db", "second");
  EXPECT_THROW(DatabaseLock(dir / "hsc.db", "third"), DatabaseInUseError);
  EXPECT_EQ(again.path(), dir / "hsc.db.lock");
}

}  // namespace
}  // namespace hsc::storage
