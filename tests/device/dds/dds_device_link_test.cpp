#include "hsc/device/dds/dds_device_link.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "hsc/tests/support/allocation_counter.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"

namespace hsc::device {
namespace {

using std::chrono::milliseconds;
using WallClock = std::chrono::steady_clock;

DdsDeviceLinkOptions Options(bool lockstep) {
  DdsDeviceLinkOptions options;
  options.domain_id = hsc::test::UniqueDomainId();
  options.profile = {hsc::test::TestDdsProfile().xml_file,
                     hsc::test::TestDdsProfile().participant_profile};
  options.lockstep = lockstep;
  return options;
}

TEST(DdsDeviceLink, WaitingForAbsentDeviceEndsAtItsBound) {
  DdsDeviceLink link(Options(true));
  const auto start = WallClock::now();
  EXPECT_EQ(link.WaitForDevice(milliseconds(200)), LinkResult::kTimeout);
  EXPECT_LT(WallClock::now() - start, std::chrono::seconds(5)) << "bounded, not a hang";
  EXPECT_FALSE(link.Health().connected);
  EXPECT_EQ(link.Health().incarnations_seen, 0u);
}

TEST(DdsDeviceLink, CallsBeforeAnyDeviceReportNotConnected) {
  DdsDeviceLink link(Options(true));
  FilterCommand command;
  command.seq = 1;
  command.ticks_to_advance = 17;
  DeviceSampleBatch reply;
  EXPECT_EQ(link.Step(command, &reply, milliseconds(100)), LinkResult::kNotConnected);
  DeviceControl enable;
  enable.kind = ControlKind::kEnable;
  EXPECT_EQ(link.SendControl(enable, milliseconds(100)).result, LinkResult::kNotConnected);
  DdsDeviceLink real_time(Options(false));
  EXPECT_EQ(real_time.SendCommand(command), LinkResult::kNotConnected);
  EXPECT_EQ(real_time.Step(command, &reply, milliseconds(100)), LinkResult::kWrongMode);
}

TEST(DdsDeviceLink, TakingSamplesAndReadingStatusAllocateNothing) {
  DdsDeviceLink link(Options(false));
  DeviceSampleBatch batch;
  hsc::test::ScopedAllocationCounter counter;
  std::uint64_t seen = 0;
  for (int i = 0; i < 100; ++i) {
    link.TakeSamples(&batch);
    seen += link.Status().ticks + link.Health().commands_sent;
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(seen, 0u);
}

}  // namespace
}  // namespace hsc::device
