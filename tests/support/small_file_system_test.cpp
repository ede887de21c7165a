#include "hsc/tests/support/small_file_system.hpp"

#include <gtest/gtest.h>
#include <sys/statvfs.h>

#include <filesystem>
#include <fstream>

namespace hsc::test {
namespace {

TEST(SmallFileSystem, IsATmpfsOfTheGivenSizeThatFillsAndGoesAway) {
  if (const auto why = SmallFileSystem::Unavailable()) GTEST_SKIP() << *why;
  std::filesystem::path where;
  {
    SmallFileSystem fs(4 << 20);
    where = fs.path();
    struct statvfs st {};
    ASSERT_EQ(statvfs(fs.path().c_str(), &st), 0);
    EXPECT_EQ(static_cast<std::uint64_t>(st.f_blocks) * st.f_frsize, 4u << 20);
    const std::uint64_t written = fs.Fill("filler", 1 << 20);
    EXPECT_GE(written, 2u << 20);
    EXPECT_LE(fs.FreeBytes(), 1u << 20);
    fs.Fill("filler");
    EXPECT_EQ(fs.FreeBytes(), 0u);
    std::ofstream more(fs / "more", std::ios::binary);
    more << std::string(8192, 'y');
    more.flush();
    EXPECT_FALSE(more.good()) << "a full disk refuses a write";
  }
  EXPECT_FALSE(std::filesystem::exists(where));
}

}  // namespace
}  // namespace hsc::test
