#include "hsc/app/cli/science_report.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "science_fixture.hpp"

namespace hsc::app::science {
namespace {

using test::MigStudy;
using test::OcipStudy;
using test::RecordedStudy;

TEST(ScienceReport, SaysSoWhereAComparisonHasNoData) {
  const ScienceReport mig = ComputeScienceReport(MigStudy());
  EXPECT_FALSE(mig.ocip_assistance.no_data.empty());
  EXPECT_TRUE(mig.mig_set2.no_data.empty());
  const ScienceReport ocip = ComputeScienceReport(OcipStudy());
  EXPECT_FALSE(ocip.mig_set2.no_data.empty());
  EXPECT_FALSE(ocip.mig_blocks.at(0).no_data.empty());
  const ScienceReport empty = ComputeScienceReport(StudyData{});
  EXPECT_FALSE(empty.pra.no_data.empty());
  EXPECT_FALSE(empty.initial_skill.at(0).no_data.empty());
  EXPECT_FALSE(empty.current_performance.at(0).no_data.empty());
  const std::string text = FormatMarkdown(mig);
  EXPECT_NE(text.find("No data: no participant has both a session assisted by OCIP"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("Not computed"), std::string::npos);
  const CriteriaComparison none = CompareCriteria(StudyData{}, {});
  EXPECT_FALSE(none.no_data.empty());
  const nlohmann::json j = nlohmann::json::parse(FormatJson(empty));
  EXPECT_TRUE(j["ocip_assistance"].contains("no_data"));
}

TEST(ScienceCriteria, TheCommandWritesTheReportWithEveryCriterionsPraPerSkillBin) {
  RecordedStudy study;
  ScienceOptions options;
  options.db_path = study.db;
  options.out_dir = study.dir / "report";
  options.jobs = 2;
  std::ostringstream out;
  ASSERT_EQ(RunScienceReport(options, out), 0);
  const std::string text = out.str();
  EXPECT_NE(text.find("# Science report"), std::string::npos);
  EXPECT_NE(text.find("No data: no participant has both a session assisted by OCIP"),
            std::string::npos)
      << "a MIG-style study has no OCIP assistance table";
  std::ifstream in(options.out_dir / "science-report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["trials"], 6);
  const nlohmann::json& criteria = j["criteria"];
  EXPECT_EQ(criteria["skill_source"], "synthetic skill");
  EXPECT_EQ(criteria["trials_reevaluated"], 6);
  EXPECT_EQ(criteria["live_checked"], 2);
  EXPECT_EQ(criteria["live_reproduced"], 2);
  ASSERT_EQ(criteria["bins"].size(), 3u) << "two halves and all";
  for (const nlohmann::json& bin : criteria["bins"]) {
    for (const char* name : kCriterionNames) {
      const nlohmann::json& pooled = bin["criteria"][name]["pooled_percent"];
      if (pooled.is_null()) continue;
      EXPECT_GE(pooled.get<double>(), 0.0);
      EXPECT_LE(pooled.get<double>(), 100.0);
    }
  }
  EXPECT_TRUE(std::filesystem::exists(options.out_dir / "science-report.md"));
}

}  // namespace
}  // namespace hsc::app::science
