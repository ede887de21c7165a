#include "hsc/device/dds/site_profile.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include "device_process.hpp"
#include "hsc/app/site/site_credentials.hpp"
#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::device {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using test_support::kTestLivelinessLeaseMs;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string ErrorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(SiteHostConfig, ReadsBackWhatItWrote) {
  hsc::test::TempDir dir("hsc-site-conf");
  const SiteHostConfig written{.site = "clinic-b",
                               .host = "station2",
                               .role = SiteRole::kObserver,
                               .address = "10.213.4.2",
                               .peers = {"10.213.4.1", "10.213.4.9"},
                               .domain_id = 17};
  WriteSiteHostConfig(dir.path().string(), written);
  const SiteHostConfig read = ReadSiteHostConfig(dir.path().string());
  EXPECT_EQ(read.site, written.site);
  EXPECT_EQ(read.host, written.host);
  EXPECT_EQ(read.role, written.role);
  EXPECT_EQ(read.address, written.address);
  EXPECT_EQ(read.peers, written.peers);
  EXPECT_EQ(read.domain_id, written.domain_id);
}

TEST(SiteHostConfig, ABadLineIsRefusedWithItsFileAndLine) {
  hsc::test::TempDir dir("hsc-site-conf");
  const std::string good = "site=a\nhost=b\nrole=robot\naddress=10.0.0.1\npeers=\ndomain=3\n";
  const auto error_with = [&](const std::string& text) {
    WriteText(dir / SiteFiles::kConfig, text);
    return ErrorOf([&] { ReadSiteHostConfig(dir.path().string()); });
  };
  EXPECT_EQ(error_with(good), "");
  EXPECT_NE(error_with(good + "colour=red\n").find("site.conf:7: unknown key 'colour'"),
            std::string::npos);
  EXPECT_NE(error_with("site=a\nhost=b\nrole=boss\naddress=10.0.0.1\npeers=\ndomain=3\n")
                .find("site role 'boss': expected station, robot or observer"),
            std::string::npos);
  EXPECT_NE(error_with("site=a\nhost=b\nrole=robot\naddress=10.0.0.1\npeers=\ndomain=300\n")
                .find("domain '300'"),
            std::string::npos);
  EXPECT_NE(error_with("site=a\nhost=b\nrole=robot\npeers=\ndomain=1\n").find("no 'address='"),
            std::string::npos);
  EXPECT_NE(error_with("site=a\nhost=b\nrole=robot\naddress=10.0.0.1\npeers=robot\ndomain=1\n")
                .find("peer 'robot'"),
            std::string::npos);
}

// A site on this host's loopback (both PCs at 127.0.0.1) in the test's own domain.
class SiteOnLoopback : public ::testing::Test {
 protected:
  void SetUp() override {
    app::InitSite({.out_dir = site_.string(),
                   .site_name = "loopback",
                   .robot_address = "127.0.0.1",
                   .station_address = "127.0.0.1",
                   .domain_id = lease_.id()});
  }

  std::string Host(const char* name) const { return (site_ / name).string(); }

  DdsDeviceLinkOptions LinkOptions(const DdsProfile& profile) const {
    DdsDeviceLinkOptions options;
    options.domain_id = lease_.id();
    options.profile = profile;
    options.timing = test_support::TestTiming();
    options.lockstep = true;
    return options;
  }

  std::unique_ptr<hsc::test::ChildProcess> StartSecuredDevice() {
    const DeviceCommandLine line{.mode = "lockstep",
                                 .site = Host("robot"),
                                 .liveliness_lease_ms = kTestLivelinessLeaseMs,
                                 .command_deadline_ms = 1000,
                                 .watchdog_lease_ms = 10000,
                                 .lockstep_wall_lease_ms = 10000};
    std::vector<std::string> args = {HSC_NACT3D_DEVICE};
    for (std::string& arg : DeviceArguments(line)) args.push_back(std::move(arg));
    auto device = hsc::test::ChildProcess::Start(args);
    EXPECT_TRUE(device->WaitForLine("ready", milliseconds(15000))) << device->Output();
    return device;
  }

  hsc::test::DomainLease lease_;
  hsc::test::TempDir dir_{"hsc-site"};
  fs::path site_ = dir_ / "site";
};

TEST_F(SiteOnLoopback, AKeyOthersCanReadIsRefusedByName) {
  ::chmod((site_ / "station" / SiteFiles::kPrivateKey).c_str(), 0644);
  const std::string error = ErrorOf([&] { LoadSiteProfile(Host("station")); });
  EXPECT_NE(error.find("private key"), std::string::npos) << error;
  EXPECT_NE(error.find("mode 0644"), std::string::npos) << error;
  EXPECT_NE(error.find("expected mode 0600"), std::string::npos) << error;
}

TEST_F(SiteOnLoopback, TheProfileHasOnlyTheHostsAddressAndTheSecurityPlugins) {
  const SiteProfile site = LoadSiteProfile(Host("station"));
  std::ifstream in(site.profile.xml_file);
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(xml.find("ulticast"), std::string::npos) << "no multicast locator";
  EXPECT_NE(xml.find("<interfaceWhiteList><address>127.0.0.1</address>"), std::string::npos);
  for (const char* plugin :
       {"builtin.PKI-DH", "builtin.Access-Permissions", "builtin.AES-GCM-GMAC"}) {
    EXPECT_NE(xml.find(plugin), std::string::npos) << plugin;
  }
  EXPECT_NE(xml.find("file://" + fs::absolute(site_ / "station").string() + "/identity.key"),
            std::string::npos)
      << "the key is used where it is, never copied";
}

TEST_F(SiteOnLoopback, TheUnsecuredVariantHasTheSameAddressesAndNoSecurityUnderItsOwnName) {
  const SiteProfile secured = LoadSiteProfile(Host("station"));
  const DdsProfile plain =
      WriteUnsecuredSiteProfile(Host("station"), (dir_ / "plain.xml").string());
  const auto text = [](const std::string& file) {
    std::ifstream in(file);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  std::string with = text(secured.profile.xml_file);
  const std::string without = text(plain.xml_file);
  EXPECT_EQ(without.find("dds.sec."), std::string::npos) << without;
  EXPECT_NE(plain.participant_profile, secured.profile.participant_profile)
      << "Fast DDS keeps loaded profiles by name: both can be used in one process";
  // Apart from its name and the security properties, the same profile.
  const std::size_t policy = with.find("        <propertiesPolicy>");
  const std::size_t policy_end = with.find("</propertiesPolicy>\n");
  ASSERT_NE(policy, std::string::npos);
  with.erase(policy, policy_end + 20 - policy);
  for (std::size_t at = with.find(secured.profile.participant_profile); at != std::string::npos;
       at = with.find(secured.profile.participant_profile, at + 1)) {
    with.replace(at, secured.profile.participant_profile.size(), plain.participant_profile);
  }
  EXPECT_EQ(with, without);
}

TEST_F(SiteOnLoopback, TheSecuredStationCommandsTheSecuredDevice) {
  auto device = StartSecuredDevice();
  DdsDeviceLink link(LinkOptions(LoadSiteProfile(Host("station")).profile));
  ASSERT_EQ(link.WaitForDevice(milliseconds(20000)), LinkResult::kOk) << device->Output();
  DeviceControl enable;
  enable.kind = ControlKind::kEnable;
  ASSERT_EQ(link.SendControl(enable, milliseconds(5000)).result, LinkResult::kOk);
  DeviceSampleBatch reply;
  for (std::uint64_t seq = 1; seq <= 20; ++seq) {
    FilterCommand command;
    command.seq = seq;
    command.mode = FilterMode::kIdle;
    command.ticks_to_advance = 17;
    ASSERT_EQ(link.Step(command, &reply, milliseconds(5000)), LinkResult::kOk) << seq;
    ASSERT_EQ(reply.count, 17u);
  }
  EXPECT_EQ(link.Status().mode, DeviceMode::kEnabled);
}

TEST_F(SiteOnLoopback, AParticipantWithoutTheSitesCertificateIsNeverMatched) {
  auto device = StartSecuredDevice();
  DdsDeviceLink station(LinkOptions(LoadSiteProfile(Host("station")).profile));
  ASSERT_EQ(station.WaitForDevice(milliseconds(20000)), LinkResult::kOk);
  // A plain participant (the loopback test profile, no security) on the same domain.
  DdsDeviceLink intruder(test_support::TestLinkOptions(lease_.id(), true));
  EXPECT_EQ(intruder.WaitForDevice(milliseconds(3000)), LinkResult::kTimeout);
  DeviceControl enable;
  enable.kind = ControlKind::kEnable;
  EXPECT_NE(intruder.SendControl(enable, milliseconds(1000)).result, LinkResult::kOk);
  std::this_thread::sleep_for(milliseconds(500));
  EXPECT_EQ(station.Status().mode, DeviceMode::kDisabled) << "the intruder's enable had no effect";
  device->Stop();
  const int reported = device->CountLines("refused participant");
  EXPECT_GE(reported, 1) << device->Output();
  // The stop line counts exactly the refusals reported (none is reported after it).
  const std::string out = device->Output();
  const std::size_t at = out.find("participants_refused=");
  ASSERT_NE(at, std::string::npos) << "the device stopped cleanly: " << out;
  EXPECT_EQ(std::stoi(out.substr(at + 21)), reported) << out;
}

TEST_F(SiteOnLoopback, AHostWithoutAWriteGrantCannotMakeACommandWriter) {
  app::AddSiteHost({.site_dir = site_.string(),
                    .host = "viewer",
                    .role = SiteRole::kObserver,
                    .address = "127.0.0.1"});
  auto device = StartSecuredDevice();
  const std::string error =
      ErrorOf([&] { DdsDeviceLink viewer(LinkOptions(LoadSiteProfile(Host("viewer")).profile)); });
  EXPECT_NE(error.find("hsc_FilterCommand"), std::string::npos) << error;
  DdsDeviceLink station(LinkOptions(LoadSiteProfile(Host("station")).profile));
  ASSERT_EQ(station.WaitForDevice(milliseconds(20000)), LinkResult::kOk);
  EXPECT_EQ(station.Status().mode, DeviceMode::kDisabled);
}

}  // namespace
}  // namespace hsc::device
