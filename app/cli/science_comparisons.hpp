#pragma once

// The paper's comparisons of `hsc report --science`, each computed on the study data beside the
// paper's own numbers, transcribed from its Results section (ARCHITECTURE §3).

#include <optional>
#include <string>
#include <vector>

#include "hsc/app/cli/science_data.hpp"
#include "hsc/app/cli/science_statistics.hpp"

namespace hsc::app::science {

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

}  // namespace hsc::app::science
