#pragma once

// Percentiles of measured round trips (the DDS latency figures of `hsc check-timing` and of
// the latency tools in tests/device/dds).

#include <algorithm>
#include <cstdio>
#include <vector>

namespace hsc::device {

struct LatencySummary {
  std::size_t count = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double p999_us = 0.0;
  double max_us = 0.0;
};

/// Nearest-rank percentiles of `samples_us` (reordered in place).
inline LatencySummary Summarize(std::vector<double>& samples_us) {
  LatencySummary s;
  s.count = samples_us.size();
  if (samples_us.empty()) return s;
  std::sort(samples_us.begin(), samples_us.end());
  const auto rank = [&](double p) {
    const auto i = static_cast<std::size_t>(p * static_cast<double>(samples_us.size() - 1) + 0.5);
    return samples_us[std::min(i, samples_us.size() - 1)];
  };
  s.p50_us = rank(0.50);
  s.p99_us = rank(0.99);
  s.p999_us = rank(0.999);
  s.max_us = samples_us.back();
  return s;
}

inline void PrintSummary(const char* name, const LatencySummary& s, std::size_t lost) {
  std::printf("%s round_trips=%zu lost=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f\n", name, s.count,
              lost, s.p50_us, s.p99_us, s.max_us);
  std::fflush(stdout);
}

}  // namespace hsc::device
