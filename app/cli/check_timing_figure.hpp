#pragma once

// One figure of `hsc check-timing` (ARCHITECTURE §9): its statistics, further values and
// budget, and the verdict of that budget; what every measurement of the self-test fills.

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hsc/app/cli/check_timing_command.hpp"

namespace hsc::app::check_timing {

using Clock = std::chrono::steady_clock;

/// One measured figure: its statistics (in `unit`), further values (bare figures, ratio,
/// counts) and its budget.
struct Figure {
  std::string name;
  std::string unit;
  std::vector<std::pair<std::string, double>> stats;         ///< p50, p99, p999, max, count
  std::vector<std::pair<std::string, double>> extra;         ///< bare_p99, ratio, ...
  std::vector<std::pair<std::string, std::int64_t>> counts;  ///< decisions, lost, overruns, ...
  std::vector<std::pair<std::string, bool>> flags;           ///< sched_fifo, mlockall
  TimingBudget budget;
  bool measured = true;  ///< False when the measurement could not run (then it fails).
  bool pass = false;
  std::string note;
};

/// The statistic, further value or count named `key`; empty when the figure has none.
std::optional<double> Value(const Figure& f, const std::string& key);

/// Sets `pass`: measured, and the budgeted statistic finite and within its limit.
void Judge(Figure* f);

/// Nearest-rank statistics of durations (reordered in place), scaled by `scale`.
std::vector<std::pair<std::string, double>> Stats(std::vector<double>& values, double scale,
                                                  bool with_p999);

/// A figure of durations measured in µs, reported in ms.
Figure MillisecondFigure(const std::string& name, std::vector<double>& durations_us,
                         std::pair<std::string, std::int64_t> count,
                         const std::map<std::string, TimingBudget>& budgets, std::string note);

}  // namespace hsc::app::check_timing
