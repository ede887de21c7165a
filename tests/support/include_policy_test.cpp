#include "hsc/tests/support/include_policy.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::test {
namespace {

std::vector<std::string> Headers(const std::vector<IncludeViolation>& v) {
  std::vector<std::string> out;
  for (const auto& x : v) out.push_back(x.header);
  return out;
}

TEST(CoreIncludePolicy, AllowsStandardEigenAndCoreHeaders) {
  const char* source = R"(
#include <cmath>
#include <vector>
#include <array>
#include <optional>
#include <random>
#include <Eigen/Dense>
#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>
#include "hsc/core/control/sac.hpp"
)";
  EXPECT_TRUE(CheckCoreIncludes(source, "ok.hpp").empty());
}

TEST(CoreIncludePolicy, RefusesBoostEvenItsMath) {
  const auto v = CheckCoreIncludes("#include <boost/math/distributions/students_t.hpp>\n", "x.cpp");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].reason, "core uses only the standard library and Eigen");
}

TEST(FolderIncludePolicy, EachFolderIncludesOnlyTheFoldersBelowIt) {
  const char* storage = R"(
#include <sqlite3.h>
#include "hsc/storage/records.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/device/messages.hpp"
// #include "hsc/app/ignored_in_a_comment.hpp"
#include "hsc/tests/support/temp_dir.hpp"
)";
  const auto v = CheckFolderIncludes(storage, "storage/x.cpp", "storage");
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].Describe(),
            "storage/x.cpp:5: #include \"hsc/device/messages.hpp\": storage/ may not include "
            "device/ (it may include base/, core/, storage/)");
  EXPECT_EQ(v[1].line, 7);
  EXPECT_TRUE(CheckFolderIncludes("#include \"hsc/ui/figures.hpp\"\n", "a.cpp", "app").empty());
  EXPECT_EQ(CheckFolderIncludes("#include \"hsc/app/x.hpp\"\n", "u.cpp", "ui").size(), 1u);
  EXPECT_EQ(CheckFolderIncludes("#include \"hsc/ui/x.hpp\"\n", "d.cpp", "device").size(), 1u);
  EXPECT_TRUE(
      CheckFolderIncludes("#include \"hsc/base/spsc_ring.hpp\"\n", "d.cpp", "device").empty());
  EXPECT_EQ(CheckFolderIncludes("#include \"hsc/core/x.hpp\"\n", "b.hpp", "base").size(), 1u);
  EXPECT_EQ(CheckFolderIncludes("#include \"hsc/base/x.hpp\"\n", "c.hpp", "core").size(), 1u);
}

TEST(BaseIncludePolicy, AllowsTheStandardLibraryAndBaseHeaders) {
  const char* source = R"(
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include "hsc/base/spsc_ring.hpp"
)";
  EXPECT_TRUE(CheckBaseIncludes(source, "ok.hpp").empty());
}

TEST(BaseIncludePolicy, RefusesOtherFoldersThirdPartyAndSystemHeaders) {
  const char* source = R"(
#include "hsc/core/model/task_state.hpp"
#include "ring.hpp"
#include <Eigen/Dense>
#include <sqlite3.h>
#include <unistd.h>
#include <sys/wait.h>
#include HSC_HEADER
)";
  const auto v = CheckBaseIncludes(source, "bad.hpp");
  ASSERT_EQ(v.size(), 7u);
  EXPECT_NE(v[0].reason.find("another folder"), std::string::npos);
  EXPECT_NE(v[1].reason.find("rooted"), std::string::npos);
  EXPECT_EQ(v[2].Describe(),
            "bad.hpp:4: #include <Eigen/Dense>: base uses only the C++ standard library");
  EXPECT_NE(v[6].reason.find("computed"), std::string::npos);
}

TEST(BaseIncludePolicy, OnlyASourceFileMayIncludeALibraryBaseLinksPrivate) {
  const char* source = "#include <openssl/evp.h>\n";
  EXPECT_TRUE(CheckBaseIncludes(source, "base/sha256.cpp").empty());
  EXPECT_EQ(CheckBaseIncludes(source, "base/sha256.hpp").size(), 1u);
  EXPECT_EQ(CheckBaseIncludes("#include <sqlite3.h>\n", "base/x.cpp").size(), 1u);
  EXPECT_TRUE(
      CheckBaseIncludes("#include <sys/wait.h>\n#include <unistd.h>\n", "base/p.cpp").empty());
  EXPECT_EQ(CheckBaseIncludes("#include <unistd.h>\n", "base/p.hpp").size(), 1u);
}

TEST(CoreIncludePolicy, RefusesThreadsStreamsFilesAndClocks) {
  const char* source = R"(#include <thread>
#include <mutex>
#include <iostream>
#include <fstream>
#include <filesystem>
#include <chrono>
#include <cstdio>
)";
  const auto v = CheckCoreIncludes(source, "bad.cpp");
  EXPECT_EQ(Headers(v), (std::vector<std::string>{"<thread>", "<mutex>", "<iostream>", "<fstream>",
                                                  "<filesystem>", "<chrono>", "<cstdio>"}));
  EXPECT_EQ(v[0].line, 1);
  EXPECT_EQ(v[6].line, 7);
  EXPECT_EQ(v[0].Describe(), "bad.cpp:1: #include <thread>: threads are not allowed in core");
}

TEST(CoreIncludePolicy, RefusesMiddlewareAndSystemHeaders) {
  const char* source = R"(
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <opencv2/core.hpp>
#include <sqlite3.h>
#include <unistd.h>
#include <pthread.h>
#include <stdio.h>
#include <boost/asio.hpp>
#include <nlohmann/json.hpp>
)";
  EXPECT_EQ(CheckCoreIncludes(source, "bad.cpp").size(), 8u);
}

TEST(CoreIncludePolicy, RefusesOtherFoldersAndUnrootedQuotedIncludes) {
  const char* source = R"(
#include "hsc/storage/writer.hpp"
#include "hsc/device/link.hpp"
#include "sac.hpp"
)";
  const auto v = CheckCoreIncludes(source, "bad.cpp");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NE(v[0].reason.find("another folder"), std::string::npos);
  EXPECT_NE(v[2].reason.find("rooted"), std::string::npos);
}

TEST(CoreIncludePolicy, SeesSpacedAndIncludeNextForms) {
  const char* source = "  #  include   <thread>\n#include_next <iostream>\n";
  EXPECT_EQ(CheckCoreIncludes(source, "bad.cpp").size(), 2u);
}

TEST(CoreIncludePolicy, RefusesComputedIncludes) {
  const auto v = CheckCoreIncludes("#include HSC_PLATFORM_HEADER\n", "bad.cpp");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].reason.find("computed"), std::string::npos);
}

TEST(CoreIncludePolicy, IgnoresIncludesInsideComments) {
  const char* source = R"(
// #include <thread>
/* #include <iostream>
   #include <mutex> */
int x;  /* inline */ // #include <fstream>
)";
  EXPECT_TRUE(CheckCoreIncludes(source, "ok.cpp").empty());
}

TEST(CoreIncludePolicy, ScansEverySourceFileInATree) {
  TempDir dir;
  std::filesystem::create_directories(dir / "core" / "control");
  std::ofstream(dir / "core" / "control" / "sac.hpp") << "#include <Eigen/Core>\n";
  std::ofstream(dir / "core" / "control" / "sac.cpp") << "#include <vector>\n#include <thread>\n";
  std::ofstream(dir / "core" / "README.md") << "#include <thread>\n";  // not a source file
  int files = 0;
  const auto v = CheckCoreIncludesInTree(dir / "core", &files);
  EXPECT_EQ(files, 2);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].file, "core/control/sac.cpp");
  EXPECT_EQ(v[0].line, 2);
}

TEST(CoreIncludePolicy, MissingTreeIsAnError) {
  EXPECT_THROW(CheckCoreIncludesInTree("/nonexistent/hsc/core"), std::runtime_error);
}

}  // namespace
}  // namespace hsc::test
