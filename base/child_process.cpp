#include "hsc/base/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <type_traits>

extern char** environ;

static_assert(std::is_same_v<pid_t, hsc::base::ProcessId>, "ProcessId is the POSIX pid_t");

// POSIX process calls: the one place the product and the tests fork and exec (ARCHITECTURE §2).

namespace hsc::base {
namespace {

// The parent's environment with `overrides` ("NAME=value") added or replaced.
std::vector<std::string> MergedEnvironment(const std::vector<std::string>& overrides) {
  std::vector<std::string> merged;
  for (char** entry = environ; entry != nullptr && *entry != nullptr; ++entry) {
    const std::string_view current(*entry);
    const auto name = current.substr(0, current.find('=') + 1);
    bool replaced = false;
    for (const auto& o : overrides) replaced = replaced || o.rfind(name, 0) == 0;
    if (!replaced) merged.emplace_back(current);
  }
  merged.insert(merged.end(), overrides.begin(), overrides.end());
  return merged;
}

std::vector<char*> CStrings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  out.reserve(strings.size() + 1);
  for (auto& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace

std::string ExitStatus::Describe() const {
  if (exited) return "exit code " + std::to_string(code);
  return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
}

ProcessId SpawnChild(const std::vector<std::string>& argv, const SpawnOptions& options) {
  if (argv.empty()) throw std::invalid_argument("SpawnChild: argv is empty");
  for (const auto& entry : options.environment) {
    if (entry.find('=') == std::string::npos) {
      throw std::invalid_argument("SpawnChild: environment entry '" + entry +
                                  "' is not of the form NAME=value");
    }
  }

  // Everything the child touches after fork() is prepared here: between fork() and exec()
  // only async-signal-safe calls are allowed.
  std::vector<std::string> args = argv;
  std::vector<std::string> env = MergedEnvironment(options.environment);
  std::vector<char*> c_args = CStrings(args);
  std::vector<char*> c_env = CStrings(env);
  const char* workdir =
      options.working_directory.empty() ? nullptr : options.working_directory.c_str();

  int exec_error[2];
  if (pipe2(exec_error, O_CLOEXEC) != 0) {
    throw std::runtime_error("cannot start '" + argv[0] + "': pipe failed: " + strerror(errno));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const int err = errno;
    close(exec_error[0]);
    close(exec_error[1]);
    throw std::runtime_error("cannot start '" + argv[0] + "': fork failed: " + strerror(err));
  }
  if (pid == 0) {
    // Child.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    if (options.output_fd >= 0) {
      dup2(options.output_fd, STDOUT_FILENO);
      dup2(options.output_fd, STDERR_FILENO);
    } else if (options.quiet) {
      const int null = open("/dev/null", O_WRONLY);
      if (null >= 0) {
        dup2(null, STDOUT_FILENO);
        close(null);
      }
    }
    if (options.stdin_from_null) {
      const int null = open("/dev/null", O_RDONLY);
      if (null >= 0) {
        dup2(null, STDIN_FILENO);
        close(null);
      }
    }
    int err = 0;
    if (workdir != nullptr && chdir(workdir) != 0) {
      err = errno;
    } else {
      if (options.search_path) {
        execvpe(c_args[0], c_args.data(), c_env.data());
      } else {
        execve(c_args[0], c_args.data(), c_env.data());
      }
      err = errno;
    }
    [[maybe_unused]] const ssize_t n = write(exec_error[1], &err, sizeof err);
    _exit(127);
  }

  // Parent: the exec-error pipe closes on a successful exec, or carries the child's errno.
  close(exec_error[1]);
  int child_errno = 0;
  ssize_t n;
  do {
    n = read(exec_error[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  close(exec_error[0]);
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    int ignored;
    waitpid(pid, &ignored, 0);
    std::string what = "cannot start '" + argv[0] + "': " + strerror(child_errno);
    if (workdir != nullptr) what += " (working directory '" + options.working_directory + "')";
    throw std::runtime_error(what);
  }
  return pid;
}

std::optional<ExitStatus> TryReapChild(ProcessId pid) {
  int raw = 0;
  pid_t r;
  do {
    r = waitpid(pid, &raw, WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == 0) return std::nullopt;
  ExitStatus status;
  if (r == pid && WIFEXITED(raw)) {
    status.exited = true;
    status.code = WEXITSTATUS(raw);
  } else if (r == pid && WIFSIGNALED(raw)) {
    status.signal = WTERMSIG(raw);
  }
  return status;
}

StopResult StopChild(ProcessId pid, std::chrono::milliseconds grace,
                     std::chrono::milliseconds kill_wait) {
  const auto wait_for_end = [pid](std::chrono::milliseconds limit) -> std::optional<ExitStatus> {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (true) {
      if (auto status = TryReapChild(pid)) return status;
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  if (auto status = TryReapChild(pid)) return {*status, false};
  kill(pid, SIGTERM);
  if (auto status = wait_for_end(grace)) return {*status, false};
  kill(pid, SIGKILL);
  if (auto status = wait_for_end(kill_wait)) return {*status, true};
  throw std::runtime_error("process " + std::to_string(pid) + " did not end after SIGKILL");
}

}  // namespace hsc::base
