#pragma once

// The acceptance criteria of `hsc report --science` compared on identical inputs: every recorded
// trial re-evaluated offline under four criteria (ARCHITECTURE §3, "Offline re-evaluation"), on
// `jobs` threads, and the rejections compared per skill tercile.

#include <array>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "hsc/app/cli/science_data.hpp"
#include "hsc/app/cli/science_statistics.hpp"
#include "hsc/core/filter/shared_control.hpp"
#include "hsc/storage/database.hpp"

namespace hsc::app::science {

/// The four criteria compared: MIG with the zero nominal (the shipped default), MIG with the
/// controller nominal, OCIP strict, OCIP with the indifference dead-band.
inline constexpr int kCriteria = 4;
extern const std::array<const char*, kCriteria> kCriterionNames;

/// The four criteria's parameters for a trial recorded with `recorded` (the cone angle γ and
/// the dead-band of a recorded OCIP criterion are kept; otherwise the defaults).
std::array<core::CriterionParams, kCriteria> ComparedCriteria(
    const core::SharedControlParams& recorded);

/// One trial re-evaluated under the four criteria.
struct TrialCriteria {
  int actions = 0;  ///< samples with |u_user| above the PRA dead-band
  std::array<int, kCriteria> rejected{};
  /// Whether the re-evaluation reproduced the recorded decisions of the applied (and shadow)
  /// criterion, when one of the four is the one recorded: empty when none is.
  std::optional<bool> reproduced_live;
};
/// Re-runs the nominal controller along the recorded states and judges the recorded u_user
/// with each criterion (two passes: each pass applies one criterion and shadows another).
TrialCriteria ReEvaluateCriteria(const core::SharedControlParams& recorded,
                                 double pra_deadband_mps2,
                                 std::span<const storage::SampleRecord> samples);

struct CriteriaBin {
  std::string label;  ///< e.g. "skill 0.20–0.45 (low)"
  int participants = 0;
  int trials = 0;                                ///< trials with at least one action
  std::array<Summary, kCriteria> pra_percent;    ///< per-trial PRA
  std::array<double, kCriteria> pooled_percent;  ///< Σ rejected / Σ actions
  /// MIG (zero, controller) minus OCIP (strict, dead-band), paired over the same trials:
  /// [mig][ocip].
  std::array<std::array<TTest, 2>, 2> mig_minus_ocip;
  std::array<std::array<EffectSize, 2>, 2> mig_minus_ocip_dz;  ///< Cohen's d_z of the same pairs
  std::array<std::array<double, 2>, 2> mean_difference{};
};
struct CriteriaComparison {
  std::string no_data;
  std::string skill_source;  ///< "synthetic skill" or "set-1 success rate"
  int trials_reevaluated = 0;
  int live_checked = 0;           ///< trials whose recorded criterion is one of the four
  int live_reproduced = 0;        ///< … whose decisions the re-evaluation reproduced exactly
  std::vector<CriteriaBin> bins;  ///< terciles of skill, then "all"
};
/// Per-participant skill used to bin: synthetic skill when every participant has one, else
/// the success rate of the participant's first set.
/// per_participant[i][j] belongs to data.participants[i].trials[j].
CriteriaComparison CompareCriteria(const StudyData& data,
                                   const std::vector<std::vector<TrialCriteria>>& per_participant);
/// Loads each trial's samples and re-evaluates it with `jobs` threads; progress lines to
/// `progress` when not null.
CriteriaComparison CompareCriteriaOnDatabase(storage::Database& db, const StudyData& data, int jobs,
                                             std::ostream* progress);

}  // namespace hsc::app::science
