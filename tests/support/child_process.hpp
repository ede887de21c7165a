#pragma once

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "hsc/base/child_process.hpp"

namespace hsc::test {

/// How a child process ended ("exit code 3", "killed by signal 9 (Killed)").
using ExitStatus = base::ExitStatus;

/// Options for ChildProcess::Start.
struct ChildOptions {
  /// Extra environment entries "NAME=value", added to (or replacing) the parent's environment.
  std::vector<std::string> environment;
  /// Working directory of the child; empty keeps the parent's.
  std::string working_directory;
};

/// A child process started by a test (base::SpawnChild), with its standard output and standard
/// error captured together, line by line.
///
/// The child gets SIGTERM if the thread that started it dies (PR_SET_PDEATHSIG), so a crashed
/// test never leaves a device process behind. It is stopped by its process id only — never a
/// process group — and always reaped: by Stop(), by WaitForExit(), or by the destructor.
class ChildProcess {
 public:
  /// Starts `argv[0]` (searched on PATH when it has no '/') with the arguments `argv[1..]`.
  /// @throws std::invalid_argument if argv is empty.
  /// @throws std::runtime_error naming the program and the reason if it cannot be started.
  static std::unique_ptr<ChildProcess> Start(const std::vector<std::string>& argv,
                                             const ChildOptions& options = {});

  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// Stops (SIGTERM, then SIGKILL) and reaps the child if it still runs.
  ~ChildProcess();

  pid_t pid() const { return pid_; }
  const std::string& program() const { return program_; }

  /// Waits until a complete output line contains `text`; returns that line, or nothing when
  /// `timeout` passes or the output ends first.
  std::optional<std::string> WaitForLine(std::string_view text, std::chrono::milliseconds timeout);

  /// Number of complete output lines that contain `text` so far.
  int CountLines(std::string_view text) const;

  /// Everything the child has printed so far.
  std::string Output() const;

  /// Whether the child is still running (reaps it if it has ended).
  bool Running();

  /// Waits for the child to end by itself; nothing if it still runs after `timeout`.
  std::optional<ExitStatus> WaitForExit(std::chrono::milliseconds timeout);

  /// Sends SIGTERM, waits up to `grace`, then SIGKILL; reaps the child and returns how it
  /// ended. Calling it again returns the same status.
  ExitStatus Stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

 private:
  ChildProcess(pid_t pid, int output_fd, std::string program);
  bool TryReap();
  void ReadOutput();

  pid_t pid_;
  int output_fd_;
  std::string program_;
  std::optional<ExitStatus> status_;

  mutable std::mutex mutex_;
  std::condition_variable output_changed_;
  std::string output_;              // guarded by mutex_
  std::vector<std::string> lines_;  // complete lines, guarded by mutex_
  bool output_closed_ = false;      // guarded by mutex_
  bool stop_reading_ = false;       // guarded by mutex_
  std::thread reader_;
};

}  // namespace hsc::test
