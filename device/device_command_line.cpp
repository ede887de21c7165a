#include "hsc/device/device_command_line.hpp"

#include <utility>

namespace hsc::device {

std::vector<std::string> DeviceArguments(const DeviceCommandLine& line) {
  const auto number = [](const std::optional<int>& value) {
    return value ? std::to_string(*value) : std::string();
  };
  const std::pair<const char*, std::string> optional[] = {
      {"--participant", line.participant},
      {"--profile", line.profile},
      {"--participant-profile", line.participant_profile},
      {"--liveliness-lease-ms", number(line.liveliness_lease_ms)},
      {"--command-deadline-ms", number(line.command_deadline_ms)},
      {"--watchdog-lease-ms", number(line.watchdog_lease_ms)},
      {"--lockstep-wall-lease-ms", number(line.lockstep_wall_lease_ms)}};
  // A site folder names the domain itself (nact3d-device refuses both).
  std::vector<std::string> args =
      line.site.empty()
          ? std::vector<std::string>{"--domain", std::to_string(line.domain), "--mode", line.mode}
          : std::vector<std::string>{"--site", line.site, "--mode", line.mode};
  for (const auto& [option, value] : optional) {
    if (value.empty()) continue;
    args.emplace_back(option);
    args.push_back(value);
  }
  return args;
}

}  // namespace hsc::device
