#include "hsc/device/dds/round_trip_timing.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "hsc/device/in_process_device_link.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"

namespace hsc::device {
namespace {

using std::chrono::milliseconds;

TEST(RoundTripTiming, MeasuresEachKindTheAskedNumberOfTimesWithNothingLost) {
  const DdsProfile profile{hsc::test::TestDdsProfile().xml_file, ""};
  const int domain = hsc::test::UniqueDomainId();
  const BareEcho echo(profile, domain, kTimedStepTicks);
  BarePing ping(profile, domain);
  ASSERT_TRUE(ping.WaitForMatch(milliseconds(15000)));

  DeviceHostOptions host;
  host.config.clock_mode = ClockMode::kLockstep;
  host.config.watchdog_lease_s = 10.0;
  host.config.lockstep_wall_lease_s = 10.0;
  host.participant_spec = "synthetic:skill=0.5,seed=2";
  InProcessDeviceLink link(host);
  DeviceControl enable;
  enable.kind = ControlKind::kEnable;
  ASSERT_EQ(link.SendControl(enable, milliseconds(3000)).result, LinkResult::kOk);

  RoundTripTimingOptions options;
  options.round_trips = 25;
  options.block = 10;
  options.warm_up = 5;
  options.timeout = milliseconds(5000);
  const RoundTripTimingResult r = MeasureRoundTrips(ping, link, options);
  EXPECT_EQ(r.bare_us.size(), 25u);
  EXPECT_EQ(r.step_us.size(), 25u);
  EXPECT_EQ(r.bare_lost, 0u);
  EXPECT_EQ(r.step_lost, 0u);
  for (const double us : r.bare_us) EXPECT_GT(us, 0.0);
}

TEST(RoundTripTiming, AReplyThatNeverComesCountsAsLostWithoutHanging) {
  const DdsProfile profile{hsc::test::TestDdsProfile().xml_file, ""};
  BarePing ping(profile, hsc::test::UniqueDomainId());  // no echo in this domain
  EXPECT_FALSE(ping.Matched());
  EXPECT_FALSE(ping.RoundTrip(milliseconds(20)));
}

}  // namespace
}  // namespace hsc::device
