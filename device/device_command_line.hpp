#pragma once

// The command line of the nact3d-device process (ARCHITECTURE §4), built in one place for every
// program that starts one: `hsc session run --spawn-device`, `hsc demo`, `hsc check-timing` and
// the tests.

#include <optional>
#include <string>
#include <vector>

namespace hsc::device {

/// nact3d-device's options. An empty text or an absent number is not passed, so the device
/// uses its own default for it. Every member has an initializer, so a designated initializer
/// names only what it sets.
struct DeviceCommandLine {
  int domain = 0;                     ///< --domain: DDS domain id, 0..232
  std::string mode = "realtime";      ///< --mode: "realtime" or "lockstep"
  std::string participant{};          ///< --participant: "none", "synthetic:…", "replay:FILE"
  std::string profile{};              ///< --profile: Fast DDS XML profile file
  std::string participant_profile{};  ///< --participant-profile: a profile name in that file
  std::string site{};  ///< --site: the robot's site folder, instead of --domain and --profile
  std::optional<int> liveliness_lease_ms{};     ///< --liveliness-lease-ms
  std::optional<int> command_deadline_ms{};     ///< --command-deadline-ms
  std::optional<int> watchdog_lease_ms{};       ///< --watchdog-lease-ms
  std::optional<int> lockstep_wall_lease_ms{};  ///< --lockstep-wall-lease-ms
};

/// The arguments (without the program's name) that start nact3d-device with `line`.
std::vector<std::string> DeviceArguments(const DeviceCommandLine& line);

}  // namespace hsc::device
