// nact3d-device as a process: its command line, its sockets, and the faults of ARCHITECTURE §4
// (the app stops sending or dies, the device dies and comes back), each over real DDS on
// loopback with a device process of its own. Latencies are printed, never asserted beyond
// generous bounds.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "device_process.hpp"
#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/tests/support/process_sockets.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::device {
namespace {

using std::chrono::milliseconds;
using namespace test_support;
using WallClock = std::chrono::steady_clock;

constexpr milliseconds kProcessAckTimeout(5000);
constexpr milliseconds kFaultBound(10000);

double MsSince(WallClock::time_point start) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - start).count();
}

DeviceControl ProcessControl(ControlKind kind) {
  DeviceControl control;
  control.kind = kind;
  return control;
}

FilterCommand IdleCommand(std::uint64_t seq, std::uint32_t ticks) {
  FilterCommand command;
  command.seq = seq;
  command.mode = FilterMode::kIdle;
  command.ticks_to_advance = ticks;
  return command;
}

bool InSafeHold(const DeviceStatus& status, std::uint32_t fault) {
  return status.mode == DeviceMode::kSafeHold && (status.latched_faults & fault) != 0;
}

// A device started for one test, and a link to it.
struct Rig {
  Rig(const std::string& mode, WatchdogLeases leases, const std::vector<std::string>& extra = {})
      : lockstep(mode == "lockstep"), domain(hsc::test::UniqueDomainId()) {
    device = StartDevice(mode, domain, leases, &why, extra);
    if (device == nullptr) return;
    link = std::make_unique<DdsDeviceLink>(TestLinkOptions(domain, lockstep));
    connected = link->WaitForDevice(milliseconds(15000)) == LinkResult::kOk;
  }
  bool lockstep;
  int domain;
  std::string why;
  std::unique_ptr<hsc::test::ChildProcess> device;
  std::unique_ptr<DdsDeviceLink> link;
  bool connected = false;
};

TEST(Nact3dDevice, HelpNamesEveryOptionAndExitsZero) {
  auto device = hsc::test::ChildProcess::Start({HSC_NACT3D_DEVICE, "--help"});
  const auto status = device->WaitForExit(milliseconds(10000));
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->Succeeded()) << status->Describe();
  for (const char* option : {"--domain", "--mode", "--participant", "--profile"}) {
    EXPECT_NE(device->Output().find(option), std::string::npos) << option;
  }
}

TEST(Nact3dDevice, ABadParticipantSpecIsRefusedNamingIt) {
  auto device = hsc::test::ChildProcess::Start(DeviceArgs("realtime", hsc::test::UniqueDomainId(),
                                                          kQuietWatchdog,
                                                          {"--participant", "synthetic:skill=7"}));
  const auto status = device->WaitForExit(milliseconds(10000));
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->exited && status->code == 2) << status->Describe();
  EXPECT_NE(device->Output().find("synthetic:skill=7"), std::string::npos) << device->Output();
}

TEST(Nact3dDevice, AnUnknownModeIsRefused) {
  auto device = hsc::test::ChildProcess::Start({HSC_NACT3D_DEVICE, "--mode", "turbo"});
  const auto status = device->WaitForExit(milliseconds(10000));
  ASSERT_TRUE(status.has_value());
  EXPECT_FALSE(status->Succeeded());
  EXPECT_NE(device->Output().find("turbo"), std::string::npos) << device->Output();
}

TEST(Nact3dDevice, ListensOnLoopbackOnly) {
  Rig rig("realtime", kQuietWatchdog);
  ASSERT_NE(rig.device, nullptr) << rig.why;
  ASSERT_TRUE(rig.connected) << rig.device->Output();
  const auto sockets = hsc::test::UdpSocketsOfProcess(rig.device->pid());
  EXPECT_FALSE(sockets.empty());
  for (const auto& s : sockets) {
    EXPECT_EQ(s.local_address, "127.0.0.1")
        << "a UDP socket on " << s.local_address << ":" << s.local_port;
  }
}

TEST(Nact3dDevice, SigtermBringsTheDeviceToASafeHoldAndExitsCleanly) {
  Rig rig("realtime", kQuietWatchdog, {"--participant", "synthetic:skill=0.5,seed=3"});
  ASSERT_NE(rig.device, nullptr) << rig.why;
  ASSERT_TRUE(rig.connected);
  ASSERT_EQ(rig.link->SendControl(ProcessControl(ControlKind::kEnable), kProcessAckTimeout).result,
            LinkResult::kOk);
  for (std::uint64_t seq = 1; seq <= 20; ++seq) {
    rig.link->SendCommand(IdleCommand(seq, 0));
    std::this_thread::sleep_for(milliseconds(16));
  }
  const auto status = rig.device->Stop(milliseconds(5000));
  EXPECT_TRUE(status.Succeeded()) << status.Describe() << "\n" << rig.device->Output();
  // Its last words: in safe hold (mode 2) with only the shutdown fault latched.
  EXPECT_EQ(rig.device->CountLines("stopped mode=2 latched_faults=0x100 "), 1)
      << rig.device->Output();
}

TEST(Nact3dDevice, RealTimeAppThatStopsSendingLeavesTheDeviceInLatchedSafeHold) {
  Rig rig("realtime", kTightWatchdog);
  ASSERT_NE(rig.device, nullptr) << rig.why;
  ASSERT_TRUE(rig.connected);
  ASSERT_EQ(rig.link->SendControl(ProcessControl(ControlKind::kEnable), kProcessAckTimeout).result,
            LinkResult::kOk);
  for (std::uint64_t seq = 1; seq <= 20; ++seq) {
    rig.link->SendCommand(IdleCommand(seq, 0));
    std::this_thread::sleep_for(milliseconds(16));
  }
  ASSERT_EQ(rig.link->Status().mode, DeviceMode::kEnabled)
      << rig.link->Status().fault_reason.data();
  const auto stopped = WallClock::now();
  ASSERT_TRUE(hsc::test::WaitUntil([&] { return InSafeHold(rig.link->Status(), kFaultWatchdog); },
                                   kFaultBound))
      << "mode " << static_cast<int>(rig.link->Status().mode);
  std::printf(
      "[latency] real time: app silent -> safe hold seen by the app after %.1f ms "
      "(watchdog lease %d ms)\n",
      MsSince(stopped), kTightWatchdog.device_ms);
  EXPECT_GT(std::strlen(rig.link->Status().fault_reason.data()), 0u);
  // Latched: commands alone do not bring it back.
  rig.link->SendCommand(IdleCommand(100, 0));
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(rig.link->Status().mode, DeviceMode::kSafeHold);
}

TEST(Nact3dDevice, LockstepAppThatStopsSteppingLeavesTheDeviceInLatchedSafeHold) {
  Rig rig("lockstep", kTightWatchdog);
  ASSERT_NE(rig.device, nullptr) << rig.why;
  ASSERT_TRUE(rig.connected);
  ASSERT_EQ(rig.link->SendControl(ProcessControl(ControlKind::kEnable), kProcessAckTimeout).result,
            LinkResult::kOk);
  DeviceSampleBatch reply;
  for (std::uint64_t seq = 1; seq <= 10; ++seq) {
    ASSERT_EQ(rig.link->Step(IdleCommand(seq, 17), &reply, milliseconds(3000)), LinkResult::kOk);
  }
  ASSERT_EQ(rig.link->Status().mode, DeviceMode::kEnabled);
  const auto stopped = WallClock::now();
  ASSERT_TRUE(hsc::test::WaitUntil(
      [&] { return InSafeHold(rig.link->Status(), kFaultLockstepDeadline); }, kFaultBound))
      << "mode " << static_cast<int>(rig.link->Status().mode);
  std::printf(
      "[latency] lockstep: app silent -> safe hold seen by the app after %.1f ms "
      "(wall-clock lease %d ms)\n",
      MsSince(stopped), kTightWatchdog.lockstep_wall_ms);
  EXPECT_EQ(rig.link->Step(IdleCommand(11, 17), &reply, milliseconds(3000)), LinkResult::kOk);
  EXPECT_EQ(rig.link->Status().mode, DeviceMode::kSafeHold) << "latched until reset";
}

// The app is a separate process killed with SIGKILL; the test only watches the status.
void KilledAppLeavesTheDeviceInSafeHold(const std::string& mode, std::uint32_t fault) {
  Rig rig(mode, kTightWatchdog);
  ASSERT_NE(rig.device, nullptr) << rig.why;
  ASSERT_TRUE(rig.connected);
  auto app = hsc::test::ChildProcess::Start(
      {HSC_DEVICE_APP_PROBE, "--domain", std::to_string(rig.domain), "--profile",
       hsc::test::TestDdsProfile().xml_file, "--mode", mode, "--liveliness-lease-ms",
       std::to_string(kTestLivelinessLeaseMs), "--lifetime-s", "30"});
  ASSERT_TRUE(app->WaitForLine("feeding", milliseconds(20000))) << app->Output();
  ASSERT_TRUE(hsc::test::WaitUntil([&] { return rig.link->Status().mode == DeviceMode::kEnabled; },
                                   milliseconds(5000)));
  std::this_thread::sleep_for(milliseconds(200));
  ASSERT_EQ(rig.link->Status().mode, DeviceMode::kEnabled) << "the app keeps it fed";
  ASSERT_EQ(kill(app->pid(), SIGKILL), 0);
  const auto killed = WallClock::now();
  const auto ended = app->WaitForExit(milliseconds(5000));
  ASSERT_TRUE(ended.has_value());
  EXPECT_EQ(ended->signal, SIGKILL);
  ASSERT_TRUE(
      hsc::test::WaitUntil([&] { return InSafeHold(rig.link->Status(), fault); }, kFaultBound))
      << "mode " << static_cast<int>(rig.link->Status().mode);
  std::printf("[latency] %s: app killed -> safe hold seen after %.1f ms\n", mode.c_str(),
              MsSince(killed));
}

TEST(Nact3dDevice, RealTimeKilledAppLeavesTheDeviceInSafeHold) {
  KilledAppLeavesTheDeviceInSafeHold("realtime", kFaultWatchdog);
}

TEST(Nact3dDevice, LockstepKilledAppLeavesTheDeviceInSafeHold) {
  KilledAppLeavesTheDeviceInSafeHold("lockstep", kFaultLockstepDeadline);
}

void KilledDeviceIsReportedAndItsRestartIsFoundDisabled(const std::string& mode) {
  Rig rig(mode, kQuietWatchdog);
  ASSERT_NE(rig.device, nullptr) << rig.why;
  ASSERT_TRUE(rig.connected);
  ASSERT_EQ(rig.link->SendControl(ProcessControl(ControlKind::kEnable), kProcessAckTimeout).result,
            LinkResult::kOk);
  const std::uint64_t first = rig.link->Health().incarnation_id;

  ASSERT_EQ(kill(rig.device->pid(), SIGKILL), 0);
  const auto killed = WallClock::now();
  ASSERT_TRUE(rig.device->WaitForExit(milliseconds(5000)).has_value());
  ASSERT_TRUE(hsc::test::WaitUntil([&] { return !rig.link->Health().connected; }, kFaultBound));
  std::printf(
      "[latency] %s: device killed -> link reports it lost after %.1f ms "
      "(liveliness lease %d ms)\n",
      mode.c_str(), MsSince(killed), kTestLivelinessLeaseMs);
  EXPECT_EQ(rig.link->Health().lost_count, 1u);
  DeviceSampleBatch reply;
  EXPECT_EQ(mode == "lockstep" ? rig.link->Step(IdleCommand(1, 17), &reply, milliseconds(200))
                               : rig.link->SendCommand(IdleCommand(1, 0)),
            LinkResult::kDeviceLost);

  std::string why;
  auto restarted = StartDevice(mode, rig.domain, kQuietWatchdog, &why);
  ASSERT_NE(restarted, nullptr) << why;
  const auto started = WallClock::now();
  ASSERT_TRUE(hsc::test::WaitUntil(
      [&] {
        const LinkHealth h = rig.link->Health();
        return h.connected && h.incarnations_seen == 2;
      },
      kFaultBound));
  std::printf("[latency] %s: restarted device found after %.1f ms\n", mode.c_str(),
              MsSince(started));
  EXPECT_NE(rig.link->Health().incarnation_id, first);
  EXPECT_EQ(rig.link->Status().incarnation_id, rig.link->Health().incarnation_id);
  EXPECT_EQ(rig.link->Status().mode, DeviceMode::kDisabled) << "never re-enabled by itself";
  // Only an explicit command enables it.
  ASSERT_EQ(rig.link->WaitForDevice(milliseconds(10000)), LinkResult::kOk);
  EXPECT_EQ(rig.link->SendControl(ProcessControl(ControlKind::kEnable), kProcessAckTimeout).result,
            LinkResult::kOk);
  EXPECT_TRUE(hsc::test::WaitUntil([&] { return rig.link->Status().mode == DeviceMode::kEnabled; },
                                   milliseconds(5000)));
  const auto status = restarted->Stop(milliseconds(5000));
  EXPECT_TRUE(status.Succeeded()) << status.Describe();
}

TEST(Nact3dDevice, RealTimeKilledDeviceIsReportedAndItsRestartIsFoundDisabled) {
  KilledDeviceIsReportedAndItsRestartIsFoundDisabled("realtime");
}

TEST(Nact3dDevice, LockstepKilledDeviceIsReportedAndItsRestartIsFoundDisabled) {
  KilledDeviceIsReportedAndItsRestartIsFoundDisabled("lockstep");
}

}  // namespace
}  // namespace hsc::device
