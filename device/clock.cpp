#include "hsc/device/clock.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace hsc::device {

namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;
}  // namespace

std::int64_t SteadyClock::NowNs() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void SteadyClock::SleepUntilNs(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  // Restart after a signal: the deadline is absolute, so no time is lost.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void SimulatedClock::SleepUntilNs(std::int64_t deadline_ns) {
  if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
}

void SimulatedClock::AdvanceNs(std::int64_t delta_ns) {
  if (delta_ns < 0) {
    std::fprintf(stderr, "SimulatedClock::AdvanceNs: negative step %lld ns\n",
                 static_cast<long long>(delta_ns));
    std::abort();
  }
  now_ns_ += delta_ns;
}

std::int64_t SecondsToNs(double seconds) {
  return static_cast<std::int64_t>(std::llround(seconds * static_cast<double>(kNsPerS)));
}

}  // namespace hsc::device
