// tools/science-report.R against `hsc report --science`: the same export's statistics computed by
// R's own functions (aov with an Error term, t.test, cor.test, mauchly.test and anova.mlm's
// sphericity corrections, uniroot over pt's noncentral t) and by the report, compared number by
// number to 1e-8 relative, every statistic of science-report.json included.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../app/cli/science_study_fixture.hpp"
#include "hsc/app/cli/science_report.hpp"
#include "hsc/storage/exporter.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app::science {
namespace {

constexpr double kRelativeTolerance = 1e-8;

// Rscript on PATH, or empty.
std::string FindRscript() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::filesystem::path candidate = std::filesystem::path(dir) / "Rscript";
    if (!dir.empty() && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

// The `pointer,value` rows the script writes (write.csv: a header, both fields quoted).
std::map<std::string, double> ReadValues(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header
  std::map<std::string, double> values;
  while (std::getline(in, line)) {
    const auto comma = line.find("\",\"");
    if (line.size() < 5 || line.front() != '"' || comma == std::string::npos) {
      ADD_FAILURE() << "unexpected row in " << file << ": " << line;
      continue;
    }
    const std::string pointer = line.substr(1, comma - 1);
    const std::string value = line.substr(comma + 3, line.size() - comma - 4);
    values[pointer] = std::stod(value);
  }
  return values;
}

// Every number of the report that is a statistic of the data: not the paper's transcribed
// figures, not the offline re-evaluation (it needs the recorded samples, not trials.csv).
void CollectNumbers(const nlohmann::json& j, const std::string& pointer,
                    std::vector<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      if (key.rfind("paper", 0) == 0 || (pointer.empty() && key == "criteria")) continue;
      CollectNumbers(value, pointer + "/" + key, out);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      CollectNumbers(j[i], pointer + "/" + std::to_string(i), out);
    }
  } else if (j.is_number()) {
    out.push_back(pointer);
  }
}

struct Comparison {
  std::size_t compared = 0;
  double max_relative = 0.0;
  std::string worst;
};

// Writes the study, exports it, runs the report and the script, and compares.
Comparison CompareWithR(const std::vector<test::PlannedParticipant>& plan, const char* code,
                        const char* protocol, nlohmann::json& report) {
  const std::string rscript = FindRscript();
  hsc::test::TempDir dir("hsc-science-r");
  const std::filesystem::path db_path = dir / "hsc.db";
  {
    storage::Database db = storage::Database::Open(db_path);
    test::WriteStudy(db, code, protocol, plan, 2026);
    storage::ExportStudy(db, db.FindStudy(code)->id, dir / "export");
  }
  ScienceOptions options;
  options.db_path = db_path.string();
  options.out_dir = dir / "report";
  options.criteria = false;
  std::ostringstream markdown;
  EXPECT_EQ(RunScienceReport(options, markdown), 0);
  std::ifstream in(options.out_dir / "science-report.json");
  report = nlohmann::json::parse(in);

  const std::filesystem::path values_file = dir / "r-values.csv";
  auto r = hsc::test::ChildProcess::Start(
      {rscript, std::string(HSC_SOURCE_DIR) + "/tools/science-report.R", (dir / "export").string(),
       "--values", values_file.string()});
  const auto status = r->WaitForExit(std::chrono::seconds(120));
  if (!(status && status->Succeeded())) {
    ADD_FAILURE() << "Rscript " << (status ? status->Describe() : "did not end") << ":\n"
                  << r->Output();
    return {};
  }
  const std::map<std::string, double> values = ReadValues(values_file);

  Comparison c;
  for (const auto& [pointer, expected] : values) {
    const nlohmann::json::json_pointer ptr(pointer);
    if (!report.contains(ptr) || !report.at(ptr).is_number()) {
      ADD_FAILURE() << "R computed " << pointer << " = " << expected
                    << " but the report has no number there";
      continue;
    }
    const double actual = report.at(ptr).get<double>();
    const double scale = std::max(std::abs(actual), std::abs(expected));
    const double relative = scale == 0.0 ? 0.0 : std::abs(actual - expected) / scale;
    EXPECT_LE(relative, kRelativeTolerance)
        << pointer << ": report " << actual << ", R " << expected;
    ++c.compared;
    if (relative > c.max_relative) {
      c.max_relative = relative;
      c.worst = pointer;
    }
  }
  std::vector<std::string> numbers;
  CollectNumbers(report, "", numbers);
  for (const std::string& pointer : numbers) {
    EXPECT_EQ(values.count(pointer), 1u) << "R does not compute " << pointer;
  }
  std::cout << code << ": " << c.compared << " statistics compared with R; largest relative "
            << "difference " << c.max_relative << " (" << c.worst << ")\n";
  return c;
}

class ScienceReportAgainstR : public ::testing::Test {
 protected:
  void SetUp() override {
    if (FindRscript().empty()) {
      GTEST_SKIP() << "Rscript is not on PATH (Debian package r-base-core, listed in "
                      "debian-packages.txt and installed by `make deps`): the report cannot be "
                      "compared with R";
    }
  }
};

TEST_F(ScienceReportAgainstR, EveryStatisticOfTheMigStudyEqualsRs) {
  nlohmann::json report;
  const Comparison c = CompareWithR(test::MigPlan(), "mig-fixture", "mig-study", report);
  EXPECT_GT(c.compared, 300u);
  // The parts that must have been computed, not skipped on both sides.
  for (const nlohmann::json& anova : report["mig_anova"]) {
    EXPECT_EQ(anova["participants"]["training"], 5);
    EXPECT_EQ(anova["participants"]["control"], 3) << "C4's incomplete block leaves it out";
    ASSERT_EQ(anova["dropped"].size(), 1u);
    EXPECT_EQ(anova["dropped"][0], "C4: set 3 block 2 has 4 of 5 trials with the measure");
    EXPECT_TRUE(anova["sphericity"]["W"].is_number());
    EXPECT_TRUE(anova["effects"]["group_x_block"]["p_hf"].is_number());
  }
  for (const char* table : {"mig_set1", "mig_set2", "mig_set3"}) {
    EXPECT_TRUE(report[table]["rows"][1]["participant_means"]["test"]["t"].is_number()) << table;
  }
  EXPECT_TRUE(report["pra"]["rows"][1]["pra_percent"]["mean"].is_number()) << "OCIP shadow";
  EXPECT_TRUE(report["initial_skill"][0]["rows"][5]["ci_low"].is_number());
}

TEST_F(ScienceReportAgainstR, EveryStatisticOfTheOcipStudyEqualsRs) {
  nlohmann::json report;
  const Comparison c = CompareWithR(test::OcipPlan(), "ocip-fixture", "ocip-study", report);
  EXPECT_GT(c.compared, 300u);
  EXPECT_EQ(report["ocip_retention"]["rows"][3]["test"]["df"], 4 * 15 - 1 + 4 * 15 + 1 - 2)
      << "trained and control second sessions pooled (R3 lacks one trial, K1 has one more)";
  for (const nlohmann::json& anova : report["ocip_anova"]) {
    EXPECT_EQ(anova["participants"]["training"], 3) << "R3's incomplete block leaves it out";
    EXPECT_EQ(anova["participants"]["control"], 4);
    EXPECT_EQ(anova["levels"].size(), 3u) << "K1's sixteenth trial is no block";
    EXPECT_TRUE(anova["sphericity"]["W"].is_number());
  }
  EXPECT_TRUE(report["ocip_assistance"]["rows"][2]["participant_means"]["effect_size"]["ci_high"]
                  .is_number());
}

}  // namespace
}  // namespace hsc::app::science
