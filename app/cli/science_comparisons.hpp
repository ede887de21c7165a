#pragma once

// The paper's comparisons of `hsc report --science`, each computed on the study data beside the
// paper's own numbers, transcribed from its Results section (ARCHITECTURE §3).

#include <optional>
#include <string>
#include <vector>

#include "hsc/app/cli/science_anova.hpp"
#include "hsc/app/cli/science_data.hpp"
#include "hsc/app/cli/science_statistics.hpp"

namespace hsc::app::science {

/// A number the paper reports; empty fields were not reported.
struct PaperValue {
  std::optional<double> mean_a, sd_a, mean_b, sd_b, t, df, p;
  std::string p_text;  ///< as printed when only a bound is given, e.g. "<2.2e-16"
};

/// A comparison made on one mean per participant (each participant's mean of the measure over
/// the trials the trial-pooled comparison uses), with the same test and effect size.
struct ParticipantMeans {
  Summary a, b;
  TTest test;
  EffectSize effect;
};

/// One measure compared between a reference condition a and a condition b (difference b − a).
struct ComparisonRow {
  std::string measure;
  Summary a, b;
  TTest test;
  PaperValue paper;
  EffectSize effect;  ///< of b − a on the same values as the test
  /// The participant-level comparison; empty where the row is per participant already.
  std::optional<ParticipantMeans> participant_means;
};

struct ComparisonTable {
  std::string title;
  std::string a_label, b_label;
  std::string test_name;         ///< e.g. "paired t test"
  std::string effect_name;       ///< the effect size and its interval's method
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
/// t test. Set 2 carries the paper's means, SDs and tests; set 1 the paper's baseline tests; set
/// 3 (post-training) has none (the paper tests it only in its ANOVA).
ComparisonTable MigGroups(const StudyData& data, int set_number);

/// OCIP study, short-term retention: the second session of the trained participants (first
/// session assisted by OCIP, second unassisted) against that of the control participants (both
/// unassisted), trial by trial, Student's t test with the pooled variance as the paper's
/// t(988) shows, beside the paper's numbers.
ComparisonTable OcipRetention(const StudyData& data);

/// A mixed-design ANOVA of one measure: the group (training or control) between participants,
/// blocks of five trials within, on each participant's mean of each block. A participant without
/// every block complete (five trials with the measure) is left out and named in `dropped`.
struct PaperEffect {
  std::optional<double> f, df1, df2, p, mse, cohens_f;
  std::string p_text;  ///< as printed when only a bound is given
};
struct AnovaTable {
  std::string title;
  std::string measure;
  std::string design;          ///< the levels of the within factor and what was left out
  std::string no_data;         ///< non-empty: why the analysis could not be made
  std::string training_label;  ///< what the study calls its trained group
  std::size_t training = 0;
  std::size_t control = 0;
  std::vector<std::string> levels;   ///< e.g. "set 1 block 1"
  std::vector<std::string> dropped;  ///< "code: why"
  MixedAnova result;
  PaperEffect paper_group, paper_block, paper_interaction;
};
/// The MIG study's group × block ANOVAs: the blocks of sets 1 and 3 of the first session (set 2,
/// the assisted one, left out as the paper does), per trial measure.
std::vector<AnovaTable> MigAnova(const StudyData& data);
/// The OCIP study's 2 (trained, control) × blocks of the second session ANOVAs, per measure.
std::vector<AnovaTable> OcipAnova(const StudyData& data);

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
  TTest mig_minus_ocip;         ///< applied PRA, Welch, when both were applied
  EffectSize mig_minus_ocip_d;  ///< its Cohen's d with the noncentral-t interval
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

}  // namespace hsc::app::science
