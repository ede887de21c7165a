#pragma once

// The study data `hsc report --science` reads: each participant's complete trials from a station
// database, and the measures and trial selections the comparisons share (ARCHITECTURE §3).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/storage/database.hpp"

namespace hsc::app::science {

/// One complete trial (the last complete attempt of its session, set and trial number).
struct Trial {
  std::int64_t trial_id = 0;
  int session_number = 0;
  int set_number = 0;
  int trial_number = 0;
  std::string assistance = "none";  ///< applied criterion: none | mig | ocip
  std::string shadow_criterion;     ///< empty when none ran
  /// As stored (PRA as a fraction); empty when the trial's metrics were not computed.
  std::optional<core::TrialMetrics> metrics;

  /// The applied criterion's PRA; empty without one or without metrics.
  std::optional<double> pra() const { return metrics ? metrics->pra : std::nullopt; }
  /// The shadow criterion's PRA; empty without one or without metrics.
  std::optional<double> shadow_pra() const { return metrics ? metrics->shadow_pra : std::nullopt; }
};

struct Participant {
  std::string code;
  std::string group;
  std::optional<double> synthetic_skill;
  std::vector<Trial> trials;  ///< session, set, trial order
};

struct StudyData {
  std::string study_code;
  std::vector<Participant> participants;
};

/// Every participant of the study (withdrawn ones too: their complete trials count) with their
/// complete trials.
StudyData LoadStudyData(storage::Database& db, const std::string& study_code);

namespace detail {
template <auto Member>
double MetricOf(const core::TrialMetrics& m) {
  return static_cast<double>(m.*Member);
}
}  // namespace detail

/// A trial measure: its name as the report prints it and its value in the stored metrics.
struct Measure {
  const char* name;
  double (*value)(const core::TrialMetrics&);  ///< success as 1 or 0

  /// The measure of a trial; empty when its metrics were not computed.
  std::optional<double> Of(const Trial& t) const {
    return t.metrics ? std::optional<double>(value(*t.metrics)) : std::nullopt;
  }
};
inline constexpr Measure kSuccess{"Success rate", &detail::MetricOf<&core::TrialMetrics::success>};
inline constexpr Measure kBalance{"Balance time (s)",
                                  &detail::MetricOf<&core::TrialMetrics::balance_time_s>};
inline constexpr Measure kTimeToSuccess{"Time to success (s)",
                                        &detail::MetricOf<&core::TrialMetrics::time_to_success_s>};
inline constexpr Measure kError{"RMS error", &detail::MetricOf<&core::TrialMetrics::rms_error>};
inline constexpr Measure kErgodic{"Ergodic metric",
                                  &detail::MetricOf<&core::TrialMetrics::ergodic_metric>};
/// The per-trial measures the paper compares (success rate is compared per participant).
inline constexpr Measure kTrialMeasures[] = {kBalance, kTimeToSuccess, kError, kErgodic};

/// The trials of a participant's first set of their first session.
std::vector<const Trial*> FirstSet(const Participant& p);
/// The mean of a measure over the trials that have it; NaN when none has.
double MeanOf(const std::vector<const Trial*>& trials, const Measure& measure);

}  // namespace hsc::app::science
