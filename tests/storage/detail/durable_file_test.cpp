#include "hsc/storage/detail/durable_file.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <fstream>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::storage::detail {
namespace {

using hsc::test::TempDir;

TEST(DurableFile, WritesEveryByteToANewFile) {
  TempDir dir("hsc-storage");
  std::vector<std::uint8_t> bytes(100'000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 7);
  WriteNewFile(dir / "a.bin", bytes);
  EXPECT_EQ(testing::ReadBytes(dir / "a.bin"), std::string(bytes.begin(), bytes.end()));
  SyncDirectory(dir.path());
}

TEST(DurableFile, NeverOverwritesAnExistingFile) {
  TempDir dir("hsc-storage");
  std::ofstream(dir / "a.bin") << "kept";
  const std::vector<std::uint8_t> bytes = {1, 2, 3};
  try {
    WriteNewFile(dir / "a.bin", bytes);
    FAIL() << "overwrote";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("a.bin"), std::string::npos) << e.what();
  }
  EXPECT_EQ(testing::ReadBytes(dir / "a.bin"), "kept");
}

TEST(DurableFile, AMissingDirectoryIsAnErrorNamingIt) {
  TempDir dir("hsc-storage");
  try {
    SyncDirectory(dir / "missing");
    FAIL() << "synced a missing directory";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(SystemError(ENOENT).empty());
}

}  // namespace
}  // namespace hsc::storage::detail
