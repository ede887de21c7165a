// The folders' dependency directions (README.md, "Layout"): nothing but app includes ui or app;
// storage, protocols and ui never include device; core includes only itself (and, by
// core_includes_test, only the standard library and Eigen). The include roots of the build
// enforce the same for what is linked; this test fails even if a link is added by mistake.

#include <gtest/gtest.h>

#include <filesystem>

#include "hsc/tests/support/include_policy.hpp"

namespace hsc::test {
namespace {

TEST(FolderArchitecture, EveryFolderIncludesOnlyTheFoldersItMayDependOn) {
  int files = 0;
  const auto violations = CheckFolderIncludesInTree(HSC_SOURCE_DIR, &files);
  std::string report;
  for (const auto& v : violations) report += v.Describe() + "\n";
  EXPECT_TRUE(violations.empty()) << report;
  EXPECT_GT(files, 200) << "every product folder was read";
  RecordProperty("files_checked", files);
}

}  // namespace
}  // namespace hsc::test
