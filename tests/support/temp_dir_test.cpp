#include "hsc/tests/support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace hsc::test {
namespace {

namespace fs = std::filesystem;

TEST(TempDir, CreatesAnEmptyWritableDirectory) {
  TempDir dir("hsc-tempdir-test");
  ASSERT_TRUE(fs::is_directory(dir.path()));
  EXPECT_TRUE(fs::is_empty(dir.path()));
  EXPECT_NE(dir.path().filename().string().find("hsc-tempdir-test-"), std::string::npos);
  std::ofstream(dir / "file.txt") << "data";
  EXPECT_TRUE(fs::exists(dir / "file.txt"));
}

TEST(TempDir, RemovesItselfAndItsContents) {
  fs::path kept;
  {
    TempDir dir;
    kept = dir.path();
    fs::create_directories(dir / "a" / "b");
    std::ofstream(dir / "a" / "b" / "c.txt") << "data";
  }
  EXPECT_FALSE(fs::exists(kept));
}

TEST(TempDir, TwoDirectoriesAreDistinct) {
  TempDir first;
  TempDir second;
  EXPECT_NE(first.path(), second.path());
}

}  // namespace
}  // namespace hsc::test
