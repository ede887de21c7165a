#include "hsc/app/cli/set_outcomes.hpp"

#include <cstdio>

namespace hsc::app {

bool SetOutcomes::Add(const storage::TrialRecord& trial) {
  if (trial.status != core::TrialStatus::kComplete) return false;
  ++trials_;
  assistance_ = trial.assistance;
  // A complete trial whose metrics were not computed counts as no success, no balance and no
  // time (the table's means are over its complete trials), and has no PRA.
  if (!trial.metrics) return true;
  const core::TrialMetrics& m = *trial.metrics;
  success_ += m.success ? 1.0 : 0.0;
  balance_s_ += m.balance_time_s;
  time_to_success_s_ += m.time_to_success_s;
  const std::optional<double> pra = m.pra ? m.pra : m.shadow_pra;
  if (pra) {
    pra_sum_ += *pra;
    ++pra_n_;
  }
  return true;
}

std::optional<double> SetOutcomes::pra_percent() const {
  if (pra_n_ == 0) return std::nullopt;
  return 100.0 * pra_sum_ / pra_n_;
}

std::string SetOutcomes::PraText(int decimals) const {
  const std::optional<double> pra = pra_percent();
  if (!pra) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, *pra);
  return text;
}

}  // namespace hsc::app
