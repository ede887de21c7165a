#include "hsc/device/device_command_line.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "hsc/tests/support/child_process.hpp"

namespace hsc::device {
namespace {

using Args = std::vector<std::string>;

TEST(DeviceCommandLine, GivesTheDomainAndModeAndOnlyTheOptionsThatAreSet) {
  DeviceCommandLine line;
  line.domain = 17;
  line.mode = "lockstep";
  EXPECT_EQ(DeviceArguments(line), (Args{"--domain", "17", "--mode", "lockstep"}));
}

TEST(DeviceCommandLine, GivesEveryOptionThatIsSetWithItsValue) {
  DeviceCommandLine line;
  line.domain = 3;
  line.participant = "synthetic:skill=0.6,seed=4";
  line.profile = "/x/test.xml";
  line.participant_profile = "p";
  line.liveliness_lease_ms = 500;
  line.command_deadline_ms = 1000;
  line.watchdog_lease_ms = 300;
  line.lockstep_wall_lease_ms = 10000;
  EXPECT_EQ(DeviceArguments(line),
            (Args{"--domain", "3", "--mode", "realtime", "--participant",
                  "synthetic:skill=0.6,seed=4", "--profile", "/x/test.xml", "--participant-profile",
                  "p", "--liveliness-lease-ms", "500", "--command-deadline-ms", "1000",
                  "--watchdog-lease-ms", "300", "--lockstep-wall-lease-ms", "10000"}));
}

// The device's own --help lists every option the command line can give (no DDS is started).
TEST(DeviceCommandLine, EveryOptionItGivesIsOneTheDeviceKnows) {
  DeviceCommandLine line;
  line.participant = "none";
  line.profile = "f.xml";
  line.participant_profile = "p";
  line.liveliness_lease_ms = 1;
  line.command_deadline_ms = 1;
  line.watchdog_lease_ms = 1;
  line.lockstep_wall_lease_ms = 1;
  auto help = hsc::test::ChildProcess::Start({HSC_NACT3D_DEVICE, "--help"});
  const auto status = help->WaitForExit(std::chrono::milliseconds(15000));
  ASSERT_TRUE(status && status->Succeeded()) << help->Output();
  const std::string output = help->Output();
  for (const std::string& arg : DeviceArguments(line)) {
    if (arg.rfind("--", 0) == 0) {
      EXPECT_NE(output.find(arg), std::string::npos) << arg;
    }
  }
}

}  // namespace
}  // namespace hsc::device
