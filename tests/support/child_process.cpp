#include "hsc/tests/support/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "hsc/tests/support/wait.hpp"

extern char** environ;

namespace hsc::test {
namespace {

std::string Basename(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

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

std::unique_ptr<ChildProcess> ChildProcess::Start(const std::vector<std::string>& argv,
                                                  const ChildOptions& options) {
  if (argv.empty()) throw std::invalid_argument("ChildProcess::Start: argv is empty");
  for (const auto& entry : options.environment) {
    if (entry.find('=') == std::string::npos) {
      throw std::invalid_argument("ChildProcess::Start: environment entry '" + entry +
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

  int output[2];
  int exec_error[2];
  if (pipe2(output, O_CLOEXEC) != 0) {
    throw std::runtime_error("ChildProcess::Start: pipe failed: " + std::string(strerror(errno)));
  }
  if (pipe2(exec_error, O_CLOEXEC) != 0) {
    const int err = errno;
    close(output[0]);
    close(output[1]);
    throw std::runtime_error("ChildProcess::Start: pipe failed: " + std::string(strerror(err)));
  }

  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const int err = errno;
    for (int fd : {output[0], output[1], exec_error[0], exec_error[1]}) close(fd);
    throw std::runtime_error("cannot start '" + argv[0] + "': fork failed: " + strerror(err));
  }
  if (pid == 0) {
    // Child.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    dup2(output[1], STDOUT_FILENO);
    dup2(output[1], STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    int err = 0;
    if (workdir != nullptr && chdir(workdir) != 0) {
      err = errno;
    } else {
      execvpe(c_args[0], c_args.data(), c_env.data());
      err = errno;
    }
    [[maybe_unused]] const ssize_t n = write(exec_error[1], &err, sizeof err);
    _exit(127);
  }

  // Parent.
  close(output[1]);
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
    close(output[0]);
    std::string what = "cannot start '" + argv[0] + "': " + strerror(child_errno);
    if (workdir != nullptr) what += " (working directory '" + options.working_directory + "')";
    throw std::runtime_error(what);
  }
  return std::unique_ptr<ChildProcess>(new ChildProcess(pid, output[0], Basename(argv[0])));
}

ChildProcess::ChildProcess(pid_t pid, int output_fd, std::string program)
    : pid_(pid), output_fd_(output_fd), program_(std::move(program)) {
  reader_ = std::thread([this] { ReadOutput(); });
}

ChildProcess::~ChildProcess() {
  if (!status_) {
    try {
      Stop();
    } catch (const std::exception&) {
      // Nothing more can be done for a process that survives SIGKILL; the reader still stops.
    }
  }
  {
    std::lock_guard lock(mutex_);
    stop_reading_ = true;
  }
  reader_.join();
  close(output_fd_);
}

void ChildProcess::ReadOutput() {
  std::string partial;
  char buffer[4096];
  while (true) {
    {
      std::lock_guard lock(mutex_);
      if (stop_reading_) break;
    }
    pollfd pfd{output_fd_, POLLIN, 0};
    const int ready = poll(&pfd, 1, 50);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = read(output_fd_, buffer, sizeof buffer);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    std::lock_guard lock(mutex_);
    if (n <= 0) {
      if (!partial.empty()) lines_.push_back(std::move(partial));
      output_closed_ = true;
      output_changed_.notify_all();
      break;
    }
    output_.append(buffer, static_cast<size_t>(n));
    partial.append(buffer, static_cast<size_t>(n));
    size_t newline;
    while ((newline = partial.find('\n')) != std::string::npos) {
      lines_.push_back(partial.substr(0, newline));
      partial.erase(0, newline + 1);
    }
    output_changed_.notify_all();
  }
}

std::optional<std::string> ChildProcess::WaitForLine(std::string_view text,
                                                     std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::unique_lock lock(mutex_);
  size_t checked = 0;
  while (true) {
    for (; checked < lines_.size(); ++checked) {
      if (lines_[checked].find(text) != std::string::npos) return lines_[checked];
    }
    if (output_closed_) return std::nullopt;
    if (output_changed_.wait_until(lock, deadline) == std::cv_status::timeout &&
        checked == lines_.size()) {
      return std::nullopt;
    }
  }
}

int ChildProcess::CountLines(std::string_view text) const {
  std::lock_guard lock(mutex_);
  int count = 0;
  for (const auto& line : lines_) count += line.find(text) != std::string::npos ? 1 : 0;
  return count;
}

std::string ChildProcess::Output() const {
  std::lock_guard lock(mutex_);
  return output_;
}

bool ChildProcess::TryReap() {
  if (status_) return true;
  int raw = 0;
  pid_t r;
  do {
    r = waitpid(pid_, &raw, WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == 0) return false;
  ExitStatus status;
  if (r == pid_ && WIFEXITED(raw)) {
    status.exited = true;
    status.code = WEXITSTATUS(raw);
  } else if (r == pid_ && WIFSIGNALED(raw)) {
    status.signal = WTERMSIG(raw);
  }
  status_ = status;
  return true;
}

bool ChildProcess::Running() {
  return !TryReap();
}

std::optional<ExitStatus> ChildProcess::WaitForExit(std::chrono::milliseconds timeout) {
  if (!WaitUntil([this] { return TryReap(); }, timeout)) return std::nullopt;
  // Let the reader take the last output the child wrote before it ended.
  std::unique_lock lock(mutex_);
  output_changed_.wait_for(lock, std::chrono::milliseconds(500), [this] { return output_closed_; });
  return status_;
}

ExitStatus ChildProcess::Stop(std::chrono::milliseconds grace) {
  if (status_ || TryReap()) return *status_;
  kill(pid_, SIGTERM);
  if (auto status = WaitForExit(grace)) return *status;
  kill(pid_, SIGKILL);
  // SIGKILL cannot be caught; the bounded wait only guards against a kernel stuck in D state.
  if (auto status = WaitForExit(std::chrono::milliseconds(10000))) return *status;
  throw std::runtime_error("process " + std::to_string(pid_) + " (" + program_ +
                           ") did not end after SIGKILL");
}

}  // namespace hsc::test
