#pragma once

// The study data `hsc report --science` reads: each participant's complete trials from a station
// database, and the measures and trial selections the comparisons share (ARCHITECTURE §3).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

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
  storage::TrialMetrics metrics;    ///< PRA as a fraction, as stored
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

/// A trial measure: its name as the report prints it and its field in the stored metrics.
using Field = std::optional<double> storage::TrialMetrics::*;
struct Measure {
  const char* name;
  Field field;
};
inline constexpr Measure kSuccess{"Success rate", &storage::TrialMetrics::success};
inline constexpr Measure kBalance{"Balance time (s)", &storage::TrialMetrics::balance_time_s};
inline constexpr Measure kTimeToSuccess{"Time to success (s)",
                                        &storage::TrialMetrics::time_to_success_s};
inline constexpr Measure kError{"RMS error", &storage::TrialMetrics::rms_error};
inline constexpr Measure kErgodic{"Ergodic metric", &storage::TrialMetrics::ergodic_metric};
/// The per-trial measures the paper compares (success rate is compared per participant).
inline constexpr Measure kTrialMeasures[] = {kBalance, kTimeToSuccess, kError, kErgodic};

/// The trials of a participant's first set of their first session.
std::vector<const Trial*> FirstSet(const Participant& p);
/// The mean of a measure over the trials that have it; NaN when none has.
double MeanOf(const std::vector<const Trial*>& trials, Field field);

}  // namespace hsc::app::science
