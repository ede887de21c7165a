#include "hsc/app/cli/science_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "hsc/app/cli/science_report.hpp"
#include "science_fixture.hpp"

namespace hsc::app::science {
namespace {

TEST(ScienceFormat, NumbersHaveFixedDecimalsAndSmallOnesThreeSignificantDigits) {
  EXPECT_EQ(Num(1.23456), "1.235");
  EXPECT_EQ(Num(0.0123456), "0.0123");
  EXPECT_EQ(Num(0.0), "0.000");
  EXPECT_EQ(Num(0.0123456, 1), "0.0");
  EXPECT_EQ(Num(2.5, 0), "2");
  EXPECT_EQ(Num(std::numeric_limits<double>::quiet_NaN()), "–");
}

TEST(ScienceFormat, MarkdownAndJsonCarryTheComparisonsNumbers) {
  const ScienceReport report = ComputeScienceReport(test::MigStudy());
  const std::string md = FormatMarkdown(report);
  EXPECT_NE(md.find("# Science report: study mig-test"), std::string::npos) << md;
  // Set 2 balance time: training 5 (SD √(20/3)), control 2 (SD √(4/3)); the paper's 2.36, 1.37.
  EXPECT_NE(md.find("| Balance time (s) | 2.000 (1.155) | 5.000 (2.582) | 3.000"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 1.370 (1.780) | 2.360 (3.470) |"), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(FormatJson(report));
  EXPECT_EQ(j["study"], "mig-test");
  EXPECT_EQ(j["participants"], 4);
  const nlohmann::json& balance = j["mig_set2"]["rows"][1];
  EXPECT_EQ(balance["measure"], "Balance time (s)");
  EXPECT_DOUBLE_EQ(balance["delta"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(balance["paper"]["mean_b"].get<double>(), 2.36);
  EXPECT_TRUE(j["criteria"].is_null()) << "not computed";
}

}  // namespace
}  // namespace hsc::app::science
