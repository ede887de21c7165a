#pragma once

// What the session runner's source files share (app/session/session_runner*.cpp): the trial
// in progress and three small helpers. Internal to the runner.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "hsc/app/session/session_runner.hpp"

namespace hsc::app {
namespace detail {

using Clock = std::chrono::steady_clock;

inline void CopyText(std::array<char, 160>* out, const std::string& text) {
  out->fill('\0');
  std::memcpy(out->data(), text.data(), std::min(text.size(), out->size() - 1));
}

inline std::string Text(const std::array<char, 160>& text) {
  return std::string(text.data(), strnlen(text.data(), text.size()));
}

inline double ToSeconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace detail

struct SessionRunner::ActiveTrial {
  TrialBegin begin;
  core::SharedControl* control = nullptr;
  double start_time_s = 0.0;
  std::shared_ptr<TrialSamples> samples;  // one of sample_buffers_, handed to the sink at the end
  TrialTiming timing;
  std::int64_t missed_at_start = 0;
};

}  // namespace hsc::app
