#pragma once

// Period error of a periodic loop: how late each tick woke after its absolute deadline.
// Preallocated histogram (2 µs bins up to 10 ms, exact maximum beyond), so adding a sample
// never allocates. The device loop and the bare clock_nanosleep reference loop both use it,
// so their figures are comparable.

#include <cstdint>
#include <vector>

namespace hsc::device {

class PeriodStats {
 public:
  /// period_s: the nominal period; an error above it counts as an overrun (a tick missed).
  explicit PeriodStats(double period_s);

  /// One tick woke error_s late (negative values count as 0). Real-time safe.
  void Add(double error_s);
  /// The q-quantile (q in [0, 1]) of the errors so far (s), to the bin width (2 µs); 0 when
  /// empty. Real-time safe (a bounded scan of the bins).
  double Quantile(double q) const;
  double max_s() const { return max_s_; }
  std::uint64_t count() const { return count_; }
  std::uint64_t overruns() const { return overruns_; }
  void Clear();

  static constexpr double kBinWidthS = 2e-6;
  static constexpr int kBins = 5000;

 private:
  double period_s_;
  std::vector<std::uint64_t> bins_;  // kBins + 1 (the last: beyond the range)
  std::uint64_t count_ = 0;
  std::uint64_t overruns_ = 0;
  double max_s_ = 0.0;
};

}  // namespace hsc::device
