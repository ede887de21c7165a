#pragma once

// A local nact3d-device started and stopped by hsc (`--spawn-device`, `hsc demo`). In a clinic
// the device process runs on the robot PC, started by the operator or its service manager.

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "hsc/base/child_process.hpp"

namespace hsc::app {

/// Where nact3d-device is: $HSC_DEVICE_BIN, next to this executable, or in the build tree's
/// device/dds folder beside app/. @throws CommandError when it is nowhere.
std::string FindDeviceBinary();

class DeviceProcess {
 public:
  /// Starts `binary` with `args` (base::SpawnChild); it is sent SIGTERM if this process dies.
  /// `quiet`: its standard output goes to /dev/null (its errors still reach ours).
  /// @throws CommandError when it cannot be started.
  DeviceProcess(const std::string& binary, const std::vector<std::string>& args,
                bool quiet = false);
  /// Stop(): SIGTERM, then SIGKILL after the grace period.
  ~DeviceProcess();
  DeviceProcess(const DeviceProcess&) = delete;
  DeviceProcess& operator=(const DeviceProcess&) = delete;

  base::ProcessId pid() const { return pid_; }
  bool Running();
  /// Stops it cleanly (SIGTERM: the device goes to safe hold first), reaps it; returns a
  /// description of how it ended.
  std::string Stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

 private:
  base::ProcessId pid_ = -1;
  std::optional<base::ExitStatus> status_;  ///< once reaped
};

}  // namespace hsc::app
