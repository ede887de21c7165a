// The site tests' two hosts (label site, root): two namespaces joined by a running veth pair,
// each end with its own address only, the link cut and restored, and nothing left afterwards.

#include "hsc/tests/support/two_hosts.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "hsc/tests/support/dds_domain.hpp"

namespace hsc::test {
namespace {

std::string Addresses(const std::string& ns) {
  std::string output;
  RunToEnd({TwoHosts::IpProgram(), "-n", ns, "-o", "-4", "addr", "show"}, &output);
  return output;
}

TEST(TwoHosts, TwoNamespacesAreJoinedByARunningLinkAndRemovedAfterwards) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root for its network namespaces";
  const DomainLease lease;
  std::string robot_ns;
  std::string station_ns;
  {
    const TwoHosts hosts(lease.id());
    ASSERT_TRUE(hosts.ok()) << hosts.error();
    robot_ns = hosts.robot_ns();
    station_ns = hosts.station_ns();
    const std::string x = std::to_string(lease.id());
    EXPECT_EQ(hosts.robot_address(), "10.213." + x + ".1");
    EXPECT_EQ(hosts.station_address(), "10.213." + x + ".2");
    // Running at once: a participant made now keeps its whitelisted address.
    EXPECT_TRUE(TwoHosts::Running(robot_ns, hosts.robot_if()));
    EXPECT_TRUE(TwoHosts::Running(station_ns, hosts.station_if()));
    const std::string robot = Addresses(robot_ns);
    const std::string station = Addresses(station_ns);
    EXPECT_NE(robot.find(hosts.robot_address() + "/30"), std::string::npos) << robot;
    EXPECT_EQ(robot.find(hosts.station_address()), std::string::npos) << robot;
    EXPECT_NE(station.find(hosts.station_address() + "/30"), std::string::npos) << station;
    EXPECT_NE(robot.find("127.0.0.1"), std::string::npos) << "loopback up: " << robot;

    ASSERT_TRUE(hosts.SetLink(false));
    EXPECT_FALSE(TwoHosts::Running(robot_ns, hosts.robot_if()));
    ASSERT_TRUE(hosts.SetLink(true));
    std::string in_robot;
    EXPECT_TRUE(RunToEnd(
        hosts.OnRobot({TwoHosts::IpProgram(), "-o", "link", "show", "dev", hosts.robot_if()}),
        &in_robot))
        << "OnRobot runs a program inside the robot's namespace: " << in_robot;
  }
  EXPECT_FALSE(std::filesystem::exists("/run/netns/" + robot_ns));
  EXPECT_FALSE(std::filesystem::exists("/run/netns/" + station_ns));
}

}  // namespace
}  // namespace hsc::test
