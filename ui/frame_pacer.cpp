#include "hsc/ui/frame_pacer.hpp"

#include <time.h>

#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hsc::ui {

namespace {

std::int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void SleepUntil(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

FrameSlot NextFrameSlot(std::int64_t deadline_ns, std::int64_t now_ns, std::int64_t period_ns) {
  FrameSlot slot;
  if (now_ns <= deadline_ns) {
    slot.wake_ns = deadline_ns;
  } else {
    // Slots whose start has passed, the current one included, are gone; take the next.
    slot.missed = (now_ns - deadline_ns) / period_ns + 1;
    slot.wake_ns = deadline_ns + slot.missed * period_ns;
  }
  slot.next_deadline_ns = slot.wake_ns + period_ns;
  return slot;
}

FramePacer::FramePacer(double fps) {
  if (!std::isfinite(fps) || fps < 1.0 || fps > 1000.0) {
    throw std::invalid_argument("frame rate " + std::to_string(fps) +
                                " fps: expected 1..1000 frames/s");
  }
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / fps));
  Restart();
}

void FramePacer::Restart() {
  deadline_ns_ = NowNs() + period_ns_;
  stats_ = PacingStats{};
}

std::int64_t FramePacer::WaitForNextFrame() {
  const FrameSlot slot = NextFrameSlot(deadline_ns_, NowNs(), period_ns_);
  SleepUntil(slot.wake_ns);
  const double late_s = static_cast<double>(NowNs() - slot.wake_ns) * 1e-9;
  if (late_s > stats_.max_late_s) stats_.max_late_s = late_s;
  deadline_ns_ = slot.next_deadline_ns;
  ++stats_.frames;
  stats_.dropped += slot.missed;
  return slot.missed;
}

}  // namespace hsc::ui
