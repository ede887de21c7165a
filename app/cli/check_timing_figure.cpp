#include "hsc/app/cli/check_timing_figure.hpp"

#include <cmath>

#include "hsc/device/dds/latency_stats.hpp"

namespace hsc::app::check_timing {

std::optional<double> Value(const Figure& f, const std::string& key) {
  for (const auto& [k, v] : f.stats)
    if (k == key) return v;
  for (const auto& [k, v] : f.extra)
    if (k == key) return v;
  for (const auto& [k, v] : f.counts)
    if (k == key) return static_cast<double>(v);
  return std::nullopt;
}

void Judge(Figure* f) {
  const std::optional<double> v = Value(*f, f->budget.stat);
  f->pass = f->measured && v.has_value() && std::isfinite(*v) && *v <= f->budget.limit;
}

std::vector<std::pair<std::string, double>> Stats(std::vector<double>& values, double scale,
                                                  bool with_p999) {
  device::LatencySummary s = device::Summarize(values);
  std::vector<std::pair<std::string, double>> out = {{"p50", s.p50_us * scale},
                                                     {"p99", s.p99_us * scale}};
  if (with_p999) out.emplace_back("p999", s.p999_us * scale);
  out.emplace_back("max", s.max_us * scale);
  return out;
}

/// A figure of durations measured in µs, reported in ms.
Figure MillisecondFigure(const std::string& name, std::vector<double>& durations_us,
                         std::pair<std::string, std::int64_t> count,
                         const std::map<std::string, TimingBudget>& budgets, std::string note) {
  Figure f;
  f.name = name;
  f.unit = "ms";
  f.stats = Stats(durations_us, 1e-3, false);
  f.counts = {std::move(count)};
  f.budget = budgets.at(name);
  f.note = std::move(note);
  return f;
}

}  // namespace hsc::app::check_timing
