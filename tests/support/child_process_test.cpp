#include "hsc/tests/support/child_process.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <stdexcept>
#include <thread>

#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::test {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

TEST(ChildProcess, WaitsForALineTheChildPrints) {
  auto child =
      ChildProcess::Start({"/bin/sh", "-c", "echo starting; echo ready 42; exec sleep 30"});
  const auto line = child->WaitForLine("ready", milliseconds(5000));
  ASSERT_TRUE(line.has_value()) << child->Output();
  EXPECT_EQ(*line, "ready 42");
  EXPECT_TRUE(child->Running());
}

TEST(ChildProcess, CapturesStandardErrorWithStandardOutput) {
  auto child = ChildProcess::Start({"/bin/sh", "-c", "echo to-stderr >&2; echo to-stdout"});
  ASSERT_TRUE(child->WaitForExit(milliseconds(5000)).has_value());
  EXPECT_EQ(child->CountLines("to-stderr"), 1);
  EXPECT_EQ(child->CountLines("to-stdout"), 1);
}

TEST(ChildProcess, ReportsTheExitCode) {
  auto child = ChildProcess::Start({"/bin/sh", "-c", "exit 3"});
  const auto status = child->WaitForExit(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->exited);
  EXPECT_EQ(status->code, 3);
  EXPECT_FALSE(status->Succeeded());
  EXPECT_EQ(status->Describe(), "exit code 3");
}

TEST(ChildProcess, LineWaitTimesOutWhenTheTextNeverComes) {
  auto child = ChildProcess::Start({"/bin/sh", "-c", "echo something-else; exec sleep 30"});
  const auto before = steady_clock::now();
  EXPECT_FALSE(child->WaitForLine("never printed", milliseconds(300)).has_value());
  const auto waited = steady_clock::now() - before;
  EXPECT_GE(waited, milliseconds(300));
  EXPECT_LT(waited, milliseconds(10000));  // bounded, not a hang
}

TEST(ChildProcess, LineWaitEndsWhenTheOutputCloses) {
  auto child = ChildProcess::Start({"/bin/sh", "-c", "echo done"});
  EXPECT_FALSE(child->WaitForLine("never printed", milliseconds(60000)).has_value());
  EXPECT_TRUE(child->WaitForExit(milliseconds(5000)).has_value());
}

TEST(ChildProcess, StopEndsAChildWithSigterm) {
  auto child = ChildProcess::Start({"/bin/sh", "-c", "echo up; exec sleep 30"});
  ASSERT_TRUE(child->WaitForLine("up", milliseconds(5000)));
  const ExitStatus status = child->Stop();
  EXPECT_FALSE(status.exited);
  EXPECT_EQ(status.signal, SIGTERM);
  EXPECT_FALSE(child->Running());
  // The process is reaped: its id no longer names a child of ours.
  EXPECT_EQ(kill(child->pid(), 0), -1);
}

TEST(ChildProcess, StopKillsAChildThatIgnoresSigterm) {
  auto child = ChildProcess::Start(
      {"/bin/sh", "-c", "trap '' TERM; echo trapped; while :; do sleep 0.05; done"});
  ASSERT_TRUE(child->WaitForLine("trapped", milliseconds(5000)));
  const ExitStatus status = child->Stop(milliseconds(300));
  EXPECT_FALSE(status.exited);
  EXPECT_EQ(status.signal, SIGKILL);
  EXPECT_EQ(status.Describe().rfind("killed by signal 9", 0), 0u) << status.Describe();
}

TEST(ChildProcess, StopTwiceReturnsTheSameStatus) {
  auto child = ChildProcess::Start({"/bin/sh", "-c", "exec sleep 30"});
  const ExitStatus first = child->Stop();
  const ExitStatus second = child->Stop();
  EXPECT_EQ(first.signal, second.signal);
  EXPECT_EQ(first.exited, second.exited);
}

TEST(ChildProcess, DestructorStopsAndReapsARunningChild) {
  pid_t pid = 0;
  {
    auto child = ChildProcess::Start({"/bin/sh", "-c", "echo up; exec sleep 30"});
    ASSERT_TRUE(child->WaitForLine("up", milliseconds(5000)));
    pid = child->pid();
  }
  EXPECT_EQ(kill(pid, 0), -1);
}

TEST(ChildProcess, ChildGetsSigtermWhenTheStartingThreadEnds) {
  // PR_SET_PDEATHSIG follows the thread that forked: a child started from a helper thread ends
  // with it. This is what keeps a crashed test from leaving a device process behind.
  std::unique_ptr<ChildProcess> child;
  std::thread starter([&] { child = ChildProcess::Start({"/bin/sh", "-c", "exec sleep 30"}); });
  starter.join();
  ASSERT_NE(child, nullptr);
  const auto status = child->WaitForExit(milliseconds(10000));
  ASSERT_TRUE(status.has_value()) << "the child outlived the thread that started it";
  EXPECT_FALSE(status->exited);
  EXPECT_EQ(status->signal, SIGTERM);
}

TEST(ChildProcess, PassesEnvironmentAndWorkingDirectory) {
  TempDir dir;
  ChildOptions options;
  options.environment = {"HSC_CHILD_TEST_VALUE=hello"};
  options.working_directory = dir.path().string();
  auto child =
      ChildProcess::Start({"/bin/sh", "-c", "echo value=$HSC_CHILD_TEST_VALUE; pwd"}, options);
  ASSERT_TRUE(child->WaitForExit(milliseconds(5000)).has_value());
  EXPECT_EQ(child->CountLines("value=hello"), 1);
  EXPECT_EQ(child->CountLines(dir.path().string()), 1) << child->Output();
}

TEST(ChildProcess, MissingProgramThrowsNamingIt) {
  try {
    ChildProcess::Start({"/nonexistent/hsc-no-such-program", "--flag"});
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent/hsc-no-such-program"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file"), std::string::npos) << what;
  }
}

TEST(ChildProcess, EmptyCommandIsRejected) {
  EXPECT_THROW(ChildProcess::Start({}), std::invalid_argument);
}

TEST(ChildProcess, MalformedEnvironmentEntryIsRejected) {
  ChildOptions options;
  options.environment = {"NO_EQUALS_SIGN"};
  EXPECT_THROW(ChildProcess::Start({"/bin/true"}, options), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::test
