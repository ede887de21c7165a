#pragma once

// `hsc report --science`: the paper's comparisons computed on a study database (simulated or
// real), next to the paper's own numbers, and the acceptance criteria compared on identical
// inputs by offline re-evaluation of the recorded trials (ARCHITECTURE §3). The parts: the study
// data (science_data), the statistics (science_statistics, science_anova), the paper's
// comparisons and analyses of variance (science_comparisons), the criteria compared
// (science_criteria), the Markdown and JSON (science_format); this header is the whole report and
// the command.

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "hsc/app/cli/science_anova.hpp"
#include "hsc/app/cli/science_comparisons.hpp"
#include "hsc/app/cli/science_criteria.hpp"
#include "hsc/app/cli/science_data.hpp"
#include "hsc/app/cli/science_format.hpp"
#include "hsc/app/cli/science_statistics.hpp"

namespace hsc::app::science {

struct ScienceReport {
  std::string study_code;
  int participants = 0;
  int trials = 0;
  ComparisonTable ocip_assistance;
  ComparisonTable mig_set1, mig_set2;
  std::vector<BlockTable> mig_blocks;
  ComparisonTable mig_set3;            ///< post-training, training vs control
  ComparisonTable ocip_retention;      ///< second session, trained vs control
  std::vector<AnovaTable> mig_anova;   ///< group × block, sets 1 and 3, per measure
  std::vector<AnovaTable> ocip_anova;  ///< group × block, second session, per measure
  PraTable pra;
  std::vector<CorrelationTable> initial_skill, current_performance;
  std::optional<CriteriaComparison> criteria;  ///< empty when not computed
};

ScienceReport ComputeScienceReport(const StudyData& data);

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
