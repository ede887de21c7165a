#include "hsc/device/period_stats.hpp"

#include <algorithm>
#include <cmath>

namespace hsc::device {

PeriodStats::PeriodStats(double period_s) : period_s_(period_s), bins_(kBins + 1, 0) {}

void PeriodStats::Add(double error_s) {
  const double e = std::isfinite(error_s) ? std::max(0.0, error_s) : period_s_ * 1e3;
  const double bin = std::floor(e / kBinWidthS);
  const int index = bin >= kBins ? kBins : static_cast<int>(bin);
  ++bins_[static_cast<std::size_t>(index)];
  ++count_;
  if (e > period_s_) ++overruns_;
  max_s_ = std::max(max_s_, e);
}

double PeriodStats::Quantile(double q) const {
  if (count_ == 0) return 0.0;
  const double clamped = std::clamp(q, 0.0, 1.0);
  // The smallest bin whose cumulative count reaches ceil(q · n) (at least one sample).
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(clamped * static_cast<double>(count_))));
  std::uint64_t cumulative = 0;
  for (int i = 0; i < kBins; ++i) {
    cumulative += bins_[static_cast<std::size_t>(i)];
    if (cumulative >= rank) return std::min((i + 1) * kBinWidthS, max_s_);
  }
  return max_s_;
}

void PeriodStats::Clear() {
  std::fill(bins_.begin(), bins_.end(), 0);
  count_ = 0;
  overruns_ = 0;
  max_s_ = 0.0;
}

}  // namespace hsc::device
