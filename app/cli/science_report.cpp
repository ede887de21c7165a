#include "hsc/app/cli/science_report.hpp"

#include <fstream>

#include "hsc/app/cli/station.hpp"

namespace hsc::app::science {

ScienceReport ComputeScienceReport(const StudyData& data) {
  ScienceReport report;
  report.study_code = data.study_code;
  report.participants = static_cast<int>(data.participants.size());
  for (const Participant& p : data.participants) report.trials += static_cast<int>(p.trials.size());
  report.ocip_assistance = OcipAssistance(data);
  report.mig_set1 = MigGroups(data, 1);
  report.mig_set2 = MigGroups(data, 2);
  report.mig_blocks = MigBlocks(data);
  report.mig_set3 = MigGroups(data, 3);
  report.ocip_retention = OcipRetention(data);
  report.mig_anova = MigAnova(data);
  report.ocip_anova = OcipAnova(data);
  report.pra = PraByCriterion(data);
  report.initial_skill = InitialSkillCorrelations(data);
  report.current_performance = CurrentPerformanceCorrelations(data);
  return report;
}

int RunScienceReport(const ScienceOptions& options, std::ostream& out) {
  if (options.jobs < 1) {
    throw CommandError("--jobs " + std::to_string(options.jobs) + ": expected 1 or more");
  }
  storage::Database db = OpenStation(options.db_path, "hsc report");
  const StudyData data = LoadStudyData(db, options.study);
  ScienceReport report = ComputeScienceReport(data);
  if (options.criteria) {
    report.criteria = CompareCriteriaOnDatabase(db, data, options.jobs, options.progress);
  }
  std::filesystem::create_directories(options.out_dir);
  const std::string markdown = FormatMarkdown(report);
  {
    std::ofstream file(options.out_dir / "science-report.md");
    file << markdown;
    if (!file)
      throw CommandError("cannot write " + (options.out_dir / "science-report.md").string());
  }
  {
    std::ofstream file(options.out_dir / "science-report.json");
    file << FormatJson(report) << "\n";
    if (!file) {
      throw CommandError("cannot write " + (options.out_dir / "science-report.json").string());
    }
  }
  out << markdown;
  out << "Wrote " << (options.out_dir / "science-report.md").string() << " and "
      << (options.out_dir / "science-report.json").string() << "\n";
  return 0;
}

}  // namespace hsc::app::science
