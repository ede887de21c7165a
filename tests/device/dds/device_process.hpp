#pragma once

// Starting a real nact3d-device for a test: the test profile, the test's own domain, leases
// generous enough for a loaded machine, and a link to it with the same timing.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/device/device_command_line.hpp"
#include "hsc/device/device_host.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"

namespace hsc::device::test_support {

/// Leases of the test devices and links (ARCHITECTURE §4: tests under load use generous ones).
inline constexpr int kTestLivelinessLeaseMs = 500;

/// Watchdog leases: long ones where a test is not about the watchdog, short ones where it is.
struct WatchdogLeases {
  int device_ms = 10000;
  int lockstep_wall_ms = 10000;
};
inline constexpr WatchdogLeases kQuietWatchdog{10000, 10000};
inline constexpr WatchdogLeases kTightWatchdog{300, 1000};

inline TopicTiming TestTiming() {
  return {kTestLivelinessLeaseMs * 1e-3, 1.0};
}

/// The command line of a test device: `mode` "lockstep" or "realtime", plus `extra`.
inline std::vector<std::string> DeviceArgs(const std::string& mode, int domain,
                                           WatchdogLeases leases,
                                           const std::vector<std::string>& extra = {}) {
  const DeviceCommandLine line{.domain = domain,
                               .mode = mode,
                               .profile = hsc::test::TestDdsProfile().xml_file,
                               .liveliness_lease_ms = kTestLivelinessLeaseMs,
                               .command_deadline_ms = 1000,
                               .watchdog_lease_ms = leases.device_ms,
                               .lockstep_wall_lease_ms = leases.lockstep_wall_ms};
  std::vector<std::string> args = {HSC_NACT3D_DEVICE};
  for (std::string& arg : DeviceArguments(line)) args.push_back(std::move(arg));
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

/// Starts a device and waits for its "ready" line; nullptr (with the output in `why`) if it
/// did not get ready in 15 s.
inline std::unique_ptr<hsc::test::ChildProcess> StartDevice(
    const std::string& mode, int domain, WatchdogLeases leases, std::string* why,
    const std::vector<std::string>& extra = {}) {
  auto device = hsc::test::ChildProcess::Start(DeviceArgs(mode, domain, leases, extra));
  if (!device->WaitForLine("ready", std::chrono::milliseconds(15000))) {
    *why = device->Output();
    return nullptr;
  }
  return device;
}

/// The in-process twin of a test device (same configuration, so the same samples).
inline DeviceHostOptions InProcessOptions(bool lockstep, WatchdogLeases leases,
                                          const std::string& participant) {
  DeviceHostOptions options;
  options.config.clock_mode = lockstep ? ClockMode::kLockstep : ClockMode::kRealTime;
  options.config.watchdog_lease_s = leases.device_ms * 1e-3;
  options.config.lockstep_wall_lease_s = leases.lockstep_wall_ms * 1e-3;
  options.participant_spec = participant;
  return options;
}

inline DdsDeviceLinkOptions TestLinkOptions(int domain, bool lockstep) {
  DdsDeviceLinkOptions options;
  options.domain_id = domain;
  options.profile = {hsc::test::TestDdsProfile().xml_file,
                     hsc::test::TestDdsProfile().participant_profile};
  options.timing = TestTiming();
  options.lockstep = lockstep;
  return options;
}

}  // namespace hsc::device::test_support
