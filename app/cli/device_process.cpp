#include "hsc/app/cli/device_process.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "hsc/app/cli/station.hpp"
#include "hsc/base/child_process.hpp"

namespace hsc::app {

std::string FindDeviceBinary() {
  if (const char* env = std::getenv("HSC_DEVICE_BIN"); env != nullptr && *env != '\0') {
    if (access(env, X_OK) == 0) return env;
    throw CommandError(std::string("HSC_DEVICE_BIN='") + env + "' is not an executable");
  }
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    for (const std::filesystem::path& candidate :
         {self.parent_path() / "nact3d-device",
          self.parent_path().parent_path() / "device" / "dds" / "nact3d-device"}) {
      if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
  }
  throw CommandError(
      "cannot find nact3d-device (looked next to hsc and in the build tree; set HSC_DEVICE_BIN)");
}

DeviceProcess::DeviceProcess(const std::string& binary, const std::vector<std::string>& args,
                             bool quiet) {
  std::vector<std::string> argv = {binary};
  argv.insert(argv.end(), args.begin(), args.end());
  base::SpawnOptions options;
  options.quiet = quiet;
  try {
    pid_ = base::SpawnChild(argv, options);
  } catch (const std::runtime_error& e) {
    throw CommandError(std::string("cannot start nact3d-device: ") + e.what());
  }
}

DeviceProcess::~DeviceProcess() {
  Stop();
}

bool DeviceProcess::Running() {
  if (status_ || pid_ <= 0) return false;
  status_ = base::TryReapChild(pid_);
  return !status_;
}

std::string DeviceProcess::Stop(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return "not started";
  if (!status_ && Running()) {
    try {
      const base::StopResult stopped = base::StopChild(pid_, grace);
      status_ = stopped.status;
      if (stopped.killed) return "did not stop within the grace period; killed";
    } catch (const std::runtime_error& e) {
      return e.what();
    }
  }
  if (status_->exited) return "exited with code " + std::to_string(status_->code);
  if (status_->signal != 0) return "ended by signal " + std::to_string(status_->signal);
  return "ended";
}

}  // namespace hsc::app
