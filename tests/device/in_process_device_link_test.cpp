#include "hsc/device/in_process_device_link.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "hsc/tests/support/allocation_counter.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::device {
namespace {

using std::chrono::milliseconds;

DeviceHostOptions Options(ClockMode mode) {
  DeviceHostOptions options;
  options.config.clock_mode = mode;
  options.config.watchdog_lease_s = 10.0;
  options.config.lockstep_wall_lease_s = 10.0;
  options.participant_spec = "synthetic:skill=0.5,seed=2";
  return options;
}

void Enable(DeviceLink& link) {
  DeviceControl enable;
  enable.kind = ControlKind::kEnable;
  ASSERT_EQ(link.SendControl(enable, milliseconds(3000)).result, LinkResult::kOk);
}

TEST(InProcessDeviceLink, LockstepStepsAllocateNothing) {
  InProcessDeviceLink link(Options(ClockMode::kLockstep));
  Enable(link);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = 17;
  DeviceSampleBatch reply;
  std::uint64_t seq = 0;
  for (int i = 0; i < 10; ++i) {
    command.seq = ++seq;
    ASSERT_EQ(link.Step(command, &reply, milliseconds(1000)), LinkResult::kOk);
  }
  int ok = 0;
  hsc::test::ScopedAllocationCounter counter;
  for (int i = 0; i < 200; ++i) {
    command.seq = ++seq;
    ok += link.Step(command, &reply, milliseconds(1000)) == LinkResult::kOk ? 1 : 0;
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(ok, 200);
}

TEST(InProcessDeviceLink, RealTimeCommandsAndSampleCollectionAllocateNothing) {
  InProcessDeviceLink link(Options(ClockMode::kRealTime));
  Enable(link);
  FilterCommand command;
  DeviceSampleBatch batch;
  std::uint32_t taken = 0;
  std::uint64_t allocations = 0;
  for (std::uint64_t seq = 1; seq <= 30; ++seq) {
    command.seq = seq;
    hsc::test::ScopedAllocationCounter counter;
    link.SendCommand(command);
    link.SendTaskState(command.task_state);
    taken += link.TakeSamples(&batch);
    allocations += counter.allocations();
    std::this_thread::sleep_for(milliseconds(16));
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(taken, 100u) << "the loop runs at 1 kHz for about half a second";
}

TEST(InProcessDeviceLink, LockstepCallsOnARealTimeDeviceAreRefused) {
  InProcessDeviceLink link(Options(ClockMode::kRealTime));
  FilterCommand command;
  command.seq = 1;
  command.ticks_to_advance = 17;
  DeviceSampleBatch reply;
  EXPECT_EQ(link.Step(command, &reply, milliseconds(100)), LinkResult::kWrongMode);
  InProcessDeviceLink lockstep(Options(ClockMode::kLockstep));
  EXPECT_EQ(lockstep.SendCommand(command), LinkResult::kWrongMode);
}

TEST(InProcessDeviceLink, ABadParticipantSpecIsAnErrorNamingIt) {
  DeviceHostOptions options = Options(ClockMode::kLockstep);
  options.participant_spec = "replay:";
  try {
    InProcessDeviceLink link(options);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("replay:"), std::string::npos) << e.what();
  }
}

// The in-process link is hsc_device's, which does not link Fast DDS: this test binary (hsc_device
// and the test helpers only) runs a lockstep session step without the library in the process.
TEST(InProcessDeviceLink, RunsWithoutFastDdsInTheProcess) {
  InProcessDeviceLink link(Options(ClockMode::kLockstep));
  Enable(link);
  FilterCommand command;
  command.seq = 1;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = 17;
  DeviceSampleBatch reply;
  ASSERT_EQ(link.Step(command, &reply, milliseconds(3000)), LinkResult::kOk);
  std::ifstream maps("/proc/self/maps");
  ASSERT_TRUE(maps.good());
  std::string line;
  int mapped = 0;
  while (std::getline(maps, line)) {
    ++mapped;
    EXPECT_EQ(line.find("libfastrtps"), std::string::npos) << line;
    EXPECT_EQ(line.find("libfastcdr"), std::string::npos) << line;
  }
  EXPECT_GT(mapped, 0);
}

}  // namespace
}  // namespace hsc::device
