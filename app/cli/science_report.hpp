#pragma once

// `hsc report --science`: the paper's comparisons computed on a study database (simulated or
// real), next to the paper's own numbers, and the acceptance criteria compared on identical
// inputs by offline re-evaluation of the recorded trials (ARCHITECTURE §3). The statistics live
// here as plain functions over plain data so they can be checked against hand-computed truth.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "hsc/core/filter/shared_control.hpp"
#include "hsc/storage/database.hpp"

namespace hsc::app::science {

// ---- the data the report reads -------------------------------------------------------------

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

// ---- statistics ----------------------------------------------------------------------------

struct Summary {
  std::size_t n = 0;
  double mean = 0.0;  ///< NaN when n = 0
  double sd = 0.0;    ///< sample SD (n − 1); NaN when n < 2
};
Summary Summarize(std::span<const double> values);

/// A t test; `valid` is false when it cannot be computed (too few values, zero variance).
struct TTest {
  bool valid = false;
  double t = 0.0;
  double df = 0.0;
  double p = 1.0;  ///< two-sided
};
/// Welch's two-sample t test of mean(a) − mean(b) (R's t.test default, as the paper's
/// fractional degrees of freedom show).
TTest WelchTTest(std::span<const double> a, std::span<const double> b);
/// Paired t test of mean(a − b); a and b must have the same length.
TTest PairedTTest(std::span<const double> a, std::span<const double> b);

/// Pearson's product-moment correlation with its two-sided test (t = r √((n−2)/(1−r²)), n − 2
/// degrees of freedom, R's cor.test).
struct Correlation {
  bool valid = false;
  std::size_t n = 0;
  double r = 0.0;
  double p = 1.0;
};
Correlation Pearson(std::span<const double> x, std::span<const double> y);

// ---- the paper's comparisons ---------------------------------------------------------------

/// A number the paper reports; empty fields were not reported.
struct PaperValue {
  std::optional<double> mean_a, sd_a, mean_b, sd_b, t, df, p;
  std::string p_text;  ///< as printed when only a bound is given, e.g. "<2.2e-16"
};

/// One measure compared between a reference condition a and a condition b (difference b − a).
struct ComparisonRow {
  std::string measure;
  Summary a, b;
  TTest test;
  PaperValue paper;
};

struct ComparisonTable {
  std::string title;
  std::string a_label, b_label;
  std::string test_name;         ///< e.g. "paired t test"
  std::string unit_of_analysis;  ///< what n counts
  std::string no_data;           ///< non-empty: why the table could not be computed
  std::vector<ComparisonRow> rows;
};

/// The paper's assistance table (OCIP study): every participant with one session assisted by
/// OCIP and one unassisted session; success rate paired per participant, the other measures
/// paired trial by trial (the k-th trial of one session with the k-th of the other).
ComparisonTable OcipAssistance(const StudyData& data);

/// MIG study, set `set_number` of the first session: participants whose set 2 was assisted by
/// MIG (training) against those whose set 2 was unassisted (control), trial by trial, Welch's
/// t test. Set 2 carries the paper's means, SDs and tests; set 1 the paper's baseline tests.
ComparisonTable MigGroups(const StudyData& data, int set_number);

/// Blocks of five trials of one set per MIG group: the mean and SD over the group's trials in
/// each block.
struct BlockRow {
  int set_number = 0;
  int block = 0;  ///< 1-based: trials 5(b−1)+1 … 5b
  Summary training, control;
};
struct BlockTable {
  std::string measure;
  std::string no_data;
  std::vector<BlockRow> rows;
};
std::vector<BlockTable> MigBlocks(const StudyData& data);

/// The PRA (percent) of the trials where a criterion was applied, and where it ran as a shadow.
struct PraRow {
  std::string criterion;  ///< mig | ocip
  std::string source;     ///< applied | shadow
  Summary pra_percent;
};
struct PraTable {
  std::string no_data;
  std::vector<PraRow> rows;
  TTest mig_minus_ocip;  ///< applied PRA, Welch, when both were applied
};
PraTable PraByCriterion(const StudyData& data);

/// A correlation of PRA (percent, per assisted trial) with a measure, with the sign the paper
/// expects and the paper's r and p.
struct CorrelationRow {
  std::string measure;
  char expected_sign = '-';
  Correlation result;
  std::optional<double> paper_r;
  std::string paper_p;
};
struct CorrelationTable {
  std::string title;
  std::string criterion;  ///< the applied criterion whose trials are correlated
  std::string no_data;
  std::vector<CorrelationRow> rows;
};
/// The paper's initial-skill table: each assisted trial's PRA against its participant's
/// performance in their first set (when that set was unassisted: success rate, mean balance
/// time, time to success, RMS error, ergodic metric) and against the synthetic skill.
std::vector<CorrelationTable> InitialSkillCorrelations(const StudyData& data);
/// The paper's current-performance table: each assisted trial's PRA against its own measures.
std::vector<CorrelationTable> CurrentPerformanceCorrelations(const StudyData& data);

// ---- criteria compared on identical inputs --------------------------------------------------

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

// ---- the whole report ----------------------------------------------------------------------

struct ScienceReport {
  std::string study_code;
  int participants = 0;
  int trials = 0;
  ComparisonTable ocip_assistance;
  ComparisonTable mig_set1, mig_set2;
  std::vector<BlockTable> mig_blocks;
  PraTable pra;
  std::vector<CorrelationTable> initial_skill, current_performance;
  std::optional<CriteriaComparison> criteria;  ///< empty when not computed
};

ScienceReport ComputeScienceReport(const StudyData& data);
/// The report as Markdown (readable as plain text too).
std::string FormatMarkdown(const ScienceReport& report);
/// The report's numbers as JSON.
std::string FormatJson(const ScienceReport& report);

struct ScienceOptions {
  std::string db_path;
  std::string study;
  std::filesystem::path out_dir;
  bool criteria = true;  ///< the offline re-evaluation (slow: the controller over every tick)
  int jobs = 2;
  std::ostream* progress = nullptr;  ///< re-evaluation progress lines (e.g. std::cerr)
};
/// Writes science-report.md and science-report.json to out_dir and the Markdown to `out`.
int RunScienceReport(const ScienceOptions& options, std::ostream& out);

}  // namespace hsc::app::science
