#include "hsc/base/child_process.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::base {
namespace {

using std::chrono::milliseconds;

// Waits (bounded) for the child to end by itself.
std::optional<ExitStatus> WaitForEnd(ProcessId pid) {
  for (int i = 0; i < 1000; ++i) {
    if (auto status = TryReapChild(pid)) return status;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return std::nullopt;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(SpawnChild, ReportsTheExitCodeAndReapsOnce) {
  const ProcessId pid = SpawnChild({"/bin/sh", "-c", "exit 3"});
  const auto status = WaitForEnd(pid);
  ASSERT_TRUE(status);
  EXPECT_TRUE(status->exited);
  EXPECT_EQ(status->code, 3);
  EXPECT_FALSE(status->Succeeded());
  EXPECT_EQ(status->Describe(), "exit code 3");
}

TEST(SpawnChild, StopEndsAChildWithSigterm) {
  const ProcessId pid = SpawnChild({"/bin/sleep", "30"});
  EXPECT_FALSE(TryReapChild(pid)) << "still running";
  const StopResult stopped = StopChild(pid, milliseconds(3000));
  EXPECT_FALSE(stopped.killed);
  EXPECT_FALSE(stopped.status.exited);
  EXPECT_EQ(stopped.status.signal, SIGTERM);
}

TEST(SpawnChild, StopKillsAChildThatIgnoresSigterm) {
  const hsc::test::TempDir dir;
  const auto ready = dir.path() / "ready";
  const ProcessId pid = SpawnChild(
      {"/bin/sh", "-c", "trap '' TERM; touch '" + ready.string() + "'; while :; do sleep 1; done"});
  for (int i = 0; i < 500 && !std::filesystem::exists(ready); ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_TRUE(std::filesystem::exists(ready));
  const StopResult stopped = StopChild(pid, milliseconds(200));
  EXPECT_TRUE(stopped.killed);
  EXPECT_EQ(stopped.status.signal, SIGKILL);
  EXPECT_NE(stopped.status.Describe().find("killed by signal 9"), std::string::npos);
}

TEST(SpawnChild, PassesEnvironmentWorkingDirectoryAndOutput) {
  const hsc::test::TempDir dir;
  const auto out_path = dir.path() / "out.txt";
  std::FILE* out = std::fopen(out_path.c_str(), "w");
  ASSERT_NE(out, nullptr);
  SpawnOptions options;
  options.environment = {"HSC_CHILD_TEST_VALUE=hello"};
  options.working_directory = dir.path().string();
  options.output_fd = fileno(out);
  options.search_path = true;
  const ProcessId pid =
      SpawnChild({"sh", "-c", "echo value=$HSC_CHILD_TEST_VALUE; pwd; echo err >&2"}, options);
  const auto status = WaitForEnd(pid);
  std::fclose(out);
  ASSERT_TRUE(status && status->Succeeded());
  const std::string text = ReadFile(out_path);
  EXPECT_NE(text.find("value=hello"), std::string::npos) << text;
  EXPECT_NE(text.find(dir.path().string()), std::string::npos) << text;
  EXPECT_NE(text.find("err"), std::string::npos) << "standard error goes there too: " << text;
}

TEST(SpawnChild, WithoutSearchingThePathAProgramNameIsAPath) {
  EXPECT_THROW(SpawnChild({"sh", "-c", "true"}), std::runtime_error);
}

TEST(SpawnChild, MissingProgramThrowsNamingIt) {
  try {
    SpawnChild({"/nonexistent/hsc-no-such-program", "--flag"});
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent/hsc-no-such-program"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file"), std::string::npos) << what;
  }
}

TEST(SpawnChild, EmptyCommandAndMalformedEnvironmentAreRejected) {
  EXPECT_THROW(SpawnChild({}), std::invalid_argument);
  SpawnOptions options;
  options.environment = {"NO_EQUALS_SIGN"};
  EXPECT_THROW(SpawnChild({"/bin/true"}, options), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::base
