// base/ holds the pieces several folders share, so it sits below all of them: this test fails
// when any file there includes something beyond the C++ standard library (ARCHITECTURE §2).

#include <gtest/gtest.h>

#include <filesystem>

#include "hsc/tests/support/include_policy.hpp"

namespace hsc::test {
namespace {

TEST(BaseArchitecture, BaseIncludesOnlyTheStandardLibrary) {
  const std::filesystem::path base = std::filesystem::path(HSC_SOURCE_DIR) / "base";
  ASSERT_TRUE(std::filesystem::is_directory(base)) << base;
  int files = 0;
  const auto violations = CheckBaseIncludesInTree(base, &files);
  std::string report;
  for (const auto& v : violations) report += v.Describe() + "\n";
  EXPECT_TRUE(violations.empty()) << report;
  EXPECT_GT(files, 0) << "base/ was read";
  RecordProperty("base_files_checked", files);
}

}  // namespace
}  // namespace hsc::test
