#include "hsc/tests/support/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "hsc/tests/support/wait.hpp"

namespace hsc::test {
namespace {

std::string Basename(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

std::unique_ptr<ChildProcess> ChildProcess::Start(const std::vector<std::string>& argv,
                                                  const ChildOptions& options) {
  if (argv.empty()) throw std::invalid_argument("ChildProcess::Start: argv is empty");
  int output[2];
  if (pipe2(output, O_CLOEXEC) != 0) {
    throw std::runtime_error("ChildProcess::Start: pipe failed: " + std::string(strerror(errno)));
  }
  base::SpawnOptions spawn;
  spawn.environment = options.environment;
  spawn.working_directory = options.working_directory;
  spawn.output_fd = output[1];
  spawn.stdin_from_null = true;
  spawn.search_path = true;
  pid_t pid = -1;
  try {
    pid = base::SpawnChild(argv, spawn);
  } catch (...) {
    close(output[0]);
    close(output[1]);
    throw;
  }
  close(output[1]);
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
  status_ = base::TryReapChild(pid_);
  return status_.has_value();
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
  status_ = base::StopChild(pid_, grace).status;
  // Let the reader take the last output the child wrote before it ended.
  std::unique_lock lock(mutex_);
  output_changed_.wait_for(lock, std::chrono::milliseconds(500), [this] { return output_closed_; });
  return *status_;
}

}  // namespace hsc::test
