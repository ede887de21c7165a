// hsc check-timing: the budget parser, the --json schema of a short run (with the real
// nact3d-device and bare echo over DDS on loopback), and that an impossible limit fails the run.
// Timings are never asserted (the suite also runs under ASan): only the schema, the exit code
// against the JSON's own pass flags, and a limit no machine can meet.

#include "hsc/app/cli/check_timing_command.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "check_timing_fixture.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app {
namespace {

using check_timing::DomainPair;
using nlohmann::json;

std::string ErrorOf(const std::vector<std::string>& overrides) {
  try {
    ParseTimingBudgets(overrides);
  } catch (const CommandError& e) {
    return e.what();
  }
  return "";
}

TEST(TimingBudgets, DefaultsAreTheDesignBudgets) {
  const auto budgets = ParseTimingBudgets({});
  EXPECT_EQ(budgets.size(), DefaultTimingBudgets().size());
  EXPECT_EQ(budgets.at("decision_mig_median").stat, "p50");
  EXPECT_DOUBLE_EQ(budgets.at("decision_mig_median").limit, 50.0);
  EXPECT_EQ(budgets.at("decision_mig_p999").stat, "p999");
  EXPECT_DOUBLE_EQ(budgets.at("decision_mig_p999").limit, 250.0);
  EXPECT_DOUBLE_EQ(budgets.at("decision_mig_allocations").limit, 0.0);
  EXPECT_EQ(budgets.at("device_loop_period_error").stat, "ratio");
  EXPECT_DOUBLE_EQ(budgets.at("device_loop_period_error").limit, 1.2);
  EXPECT_EQ(budgets.at("dds_step_round_trip").stat, "ratio");
  EXPECT_DOUBLE_EQ(budgets.at("dds_step_round_trip").limit, 1.5);
  EXPECT_DOUBLE_EQ(budgets.at("participant_frame_draw").limit, 2.0);
  EXPECT_DOUBLE_EQ(budgets.at("chunk_commit").limit, 20.0);
  EXPECT_DOUBLE_EQ(budgets.at("trial_close").limit, 50.0);
}

TEST(TimingBudgets, OverridesReplaceOnlyTheNamedLimitAndTheLastOneWins) {
  const auto budgets =
      ParseTimingBudgets({"chunk_commit=35", "dds_step_round_trip=2.5", "chunk_commit=40.5"});
  EXPECT_DOUBLE_EQ(budgets.at("chunk_commit").limit, 40.5);
  EXPECT_EQ(budgets.at("chunk_commit").stat, "p99");
  EXPECT_DOUBLE_EQ(budgets.at("dds_step_round_trip").limit, 2.5);
  EXPECT_DOUBLE_EQ(budgets.at("trial_close").limit, 50.0);
}

TEST(TimingBudgets, AnUnknownNameIsRefusedListingTheKnownOnes) {
  const std::string error = ErrorOf({"decision_median=1"});
  EXPECT_NE(error.find("unknown figure 'decision_median'"), std::string::npos) << error;
  for (const auto& [name, budget] : DefaultTimingBudgets()) {
    EXPECT_NE(error.find(name), std::string::npos) << name << " missing from: " << error;
  }
}

TEST(TimingBudgets, MalformedItemsAreRefusedSayingWhatWasExpected) {
  EXPECT_NE(ErrorOf({"chunk_commit"}).find("expected NAME=VALUE"), std::string::npos);
  EXPECT_NE(ErrorOf({"=3"}).find("expected NAME=VALUE"), std::string::npos);
  EXPECT_NE(ErrorOf({"chunk_commit="}).find("expected NAME=VALUE"), std::string::npos);
  EXPECT_NE(ErrorOf({"chunk_commit=fast"}).find("expected a number"), std::string::npos);
  EXPECT_NE(ErrorOf({"chunk_commit=20ms"}).find("expected a number"), std::string::npos);
  EXPECT_NE(ErrorOf({"chunk_commit=-1"}).find(">= 0"), std::string::npos);
  EXPECT_NE(ErrorOf({"chunk_commit=inf"}).find(">= 0"), std::string::npos);
  EXPECT_EQ(ErrorOf({"chunk_commit=0"}), "");
}

/// The shortest run that still measures every figure.
CheckTimingOptions ShortRun(const DomainPair& domains, const test::TempDir& dir) {
  CheckTimingOptions o;
  o.json_path = (dir / "timing.json").string();
  o.decisions = 40;
  o.loop_seconds = 0.1;
  o.dds_steps = 20;
  o.frames = 3;
  o.chunks = 2;
  o.trial_closes = 2;
  o.domain = domains.first->id();
  o.profile = test::TestDdsProfile().xml_file;
  o.device_binary = HSC_DEVICE_BIN;
  o.echo_binary = HSC_BIN;
  return o;
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  return json::parse(in);
}

TEST(CheckTiming, JsonHasOneObjectPerFigureWithItsStatisticsBudgetAndVerdict) {
  const DomainPair domains;
  const test::TempDir dir("check-timing");
  const CheckTimingOptions options = ShortRun(domains, dir);
  std::ostringstream out;
  const int code = RunCheckTiming(options, out);
  const json figures = ReadJson(options.json_path);
  ASSERT_TRUE(figures.is_array()) << figures.dump();

  std::set<std::string> names;
  bool all_pass = true;
  for (const json& f : figures) {
    ASSERT_TRUE(f.is_object());
    ASSERT_TRUE(f.contains("name") && f["name"].is_string()) << f.dump();
    const std::string name = f["name"];
    SCOPED_TRACE(name);
    names.insert(name);
    ASSERT_TRUE(f.contains("unit") && f["unit"].is_string());
    ASSERT_TRUE(f.contains("pass") && f["pass"].is_boolean());
    ASSERT_TRUE(f.contains("budget") && f["budget"].is_object());
    ASSERT_TRUE(f["budget"].contains("stat") && f["budget"]["stat"].is_string());
    ASSERT_TRUE(f["budget"].contains("limit") && f["budget"]["limit"].is_number());
    // The budgeted statistic is among the figure's values.
    const std::string stat = f["budget"]["stat"];
    ASSERT_TRUE(f.contains(stat) && f[stat].is_number()) << f.dump();
    for (const char* key : {"p50", "p99", "p999", "max", "bare_p99", "ratio", "count"}) {
      if (f.contains(key)) {
        EXPECT_TRUE(f[key].is_number()) << key;
      }
    }
    if (f["unit"] != "allocations") {
      for (const char* key : {"p50", "p99", "max"}) EXPECT_TRUE(f.contains(key)) << key;
      if (f.contains("p50") && f.contains("max")) {
        EXPECT_LE(f["p50"], f["max"]);
      }
    }
    all_pass = all_pass && f["pass"].get<bool>();
  }
  std::set<std::string> expected;
  for (const auto& [name, budget] : DefaultTimingBudgets()) expected.insert(name);
  expected.erase("dds_step_round_trip_site");  // measured only with --site
  expected.erase("dds_step_round_trip_link");  // and with --robot-netns
  EXPECT_EQ(names, expected);

  for (const json& f : figures) {
    if (f["name"] == "dds_step_round_trip" || f["name"] == "device_loop_period_error") {
      SCOPED_TRACE(f.dump());
      ASSERT_TRUE(f.contains("bare_p99") && f["bare_p99"].is_number());
      ASSERT_TRUE(f.contains("ratio") && f["ratio"].is_number());
      EXPECT_EQ(f["budget"]["stat"], "ratio");
    }
    if (f["name"] == "dds_step_round_trip") {
      EXPECT_EQ(f["steps"], options.dds_steps) << "every step measured: " << out.str();
    }
  }
  EXPECT_EQ(code, all_pass ? 0 : 1) << out.str();
  EXPECT_NE(out.str().find("decision_mig_median"), std::string::npos) << out.str();
}

TEST(CheckTiming, AnImpossibleLimitFailsTheRun) {
  const DomainPair domains;
  const test::TempDir dir("check-timing");
  CheckTimingOptions options = ShortRun(domains, dir);
  options.budgets = {"decision_mig_median=0.000001"};
  std::ostringstream out;
  EXPECT_EQ(RunCheckTiming(options, out), 1) << out.str();
  bool found = false;
  for (const json& f : ReadJson(options.json_path)) {
    if (f["name"] != "decision_mig_median") continue;
    found = true;
    EXPECT_DOUBLE_EQ(f["budget"]["limit"].get<double>(), 0.000001);
    EXPECT_FALSE(f["pass"].get<bool>());
  }
  EXPECT_TRUE(found);
  EXPECT_NE(out.str().find("FAIL"), std::string::npos) << out.str();
}

TEST(CheckTiming, BadOptionsAreRefusedBeforeMeasuring) {
  const test::TempDir dir("check-timing");
  CheckTimingOptions options;
  options.loop_seconds = 0.0;
  std::ostringstream out;
  EXPECT_THROW(RunCheckTiming(options, out), CommandError);
  options = {};
  options.budgets = {"nonsense=1"};
  EXPECT_THROW(RunCheckTiming(options, out), CommandError);
  options = {};
  options.json_path = (dir / "missing-folder" / "timing.json").string();
  try {
    RunCheckTiming(options, out);
    ADD_FAILURE() << "an unwritable --json path was accepted";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write"), std::string::npos) << e.what();
  }
  EXPECT_EQ(out.str().find("measuring"), std::string::npos) << out.str();
}

}  // namespace
}  // namespace hsc::app
