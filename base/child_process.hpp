#pragma once

// Starting and stopping a child process by its pid: `hsc` starts nact3d-device this way
// (`--spawn-device`, demo, check-timing) and the tests start every real process this way.

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace hsc::base {

/// A child's process id (POSIX pid_t).
using ProcessId = int;

/// How a child process ended.
struct ExitStatus {
  bool exited = false;  ///< true: it called exit(); false: a signal ended it
  int code = -1;        ///< exit code when `exited`
  int signal = 0;       ///< terminating signal when not `exited`

  /// True when it exited with code 0.
  bool Succeeded() const { return exited && code == 0; }
  /// "exit code 3" or "killed by signal 9 (Killed)".
  std::string Describe() const;
};

/// How SpawnChild starts the child.
struct SpawnOptions {
  /// Extra environment entries "NAME=value", added to (or replacing) the parent's environment.
  std::vector<std::string> environment;
  /// Working directory of the child; empty keeps the parent's.
  std::string working_directory;
  /// ≥ 0: the child's standard output and standard error both go to this descriptor.
  int output_fd = -1;
  /// Without `output_fd`: the child's standard output goes to /dev/null (errors still reach
  /// the parent's standard error).
  bool quiet = false;
  /// The child's standard input is /dev/null instead of the parent's.
  bool stdin_from_null = false;
  /// argv[0] without a '/' is looked up on PATH (otherwise it is a path as given).
  bool search_path = false;
};

/// Starts `argv[0]` with the arguments `argv[1..]`. The child gets SIGTERM when the thread that
/// started it ends (PR_SET_PDEATHSIG), starts with no signal blocked, and is never part of a
/// process group the caller signals: stop it by its pid (StopChild), always reap it.
/// @throws std::invalid_argument if argv is empty or an environment entry is not NAME=value.
/// @throws std::runtime_error "cannot start 'PROGRAM': REASON" if it cannot be started (the
///   exec failure is reported back from the child, so a missing program is an error here).
ProcessId SpawnChild(const std::vector<std::string>& argv, const SpawnOptions& options = {});

/// How the child ended, reaping it; nothing while it still runs. Never blocks.
std::optional<ExitStatus> TryReapChild(ProcessId pid);

/// What StopChild did.
struct StopResult {
  ExitStatus status;
  bool killed = false;  ///< SIGTERM was not enough within the grace period: SIGKILL ended it
};

/// Sends SIGTERM, waits up to `grace` for the child to end (polling every 10 ms), then sends
/// SIGKILL and waits up to `kill_wait`; reaps it.
/// @throws std::runtime_error naming the pid if it survives SIGKILL for `kill_wait` (a kernel
///   stuck in uninterruptible sleep).
StopResult StopChild(ProcessId pid, std::chrono::milliseconds grace,
                     std::chrono::milliseconds kill_wait = std::chrono::milliseconds(10000));

}  // namespace hsc::base
