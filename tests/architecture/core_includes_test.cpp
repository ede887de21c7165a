// core/ is pure computation: this test fails when any file there includes something beyond the
// standard library's computational headers and Eigen.

#include <gtest/gtest.h>

#include <filesystem>

#include "hsc/tests/support/include_policy.hpp"

namespace hsc::test {
namespace {

TEST(CoreArchitecture, CoreIncludesOnlyTheStandardLibraryAndEigen) {
  const std::filesystem::path core = std::filesystem::path(HSC_SOURCE_DIR) / "core";
  ASSERT_TRUE(std::filesystem::is_directory(core)) << core;
  int files = 0;
  const auto violations = CheckCoreIncludesInTree(core, &files);
  std::string report;
  for (const auto& v : violations) report += v.Describe() + "\n";
  EXPECT_TRUE(violations.empty()) << report;
  RecordProperty("core_files_checked", files);
}

}  // namespace
}  // namespace hsc::test
