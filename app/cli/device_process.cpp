#include "hsc/app/cli/device_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <thread>

#include "hsc/app/cli/station.hpp"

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
  std::vector<std::string> argv_storage;
  argv_storage.push_back(binary);
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw CommandError("cannot start nact3d-device: fork failed");
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    if (quiet) {
      const int null = open("/dev/null", O_WRONLY);
      if (null >= 0) {
        dup2(null, STDOUT_FILENO);
        close(null);
      }
    }
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
}

DeviceProcess::~DeviceProcess() {
  Stop();
}

bool DeviceProcess::Running() {
  if (reaped_ || pid_ <= 0) return false;
  const pid_t r = waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) reaped_ = true;
  return !reaped_;
}

std::string DeviceProcess::Stop(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return "not started";
  if (!reaped_ && Running()) {
    kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (Running() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (Running()) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status_, 0);
      reaped_ = true;
      return "did not stop within the grace period; killed";
    }
  }
  if (WIFEXITED(status_)) return "exited with code " + std::to_string(WEXITSTATUS(status_));
  if (WIFSIGNALED(status_)) return "ended by signal " + std::to_string(WTERMSIG(status_));
  return "ended";
}

}  // namespace hsc::app
