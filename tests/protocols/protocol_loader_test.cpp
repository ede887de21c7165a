#include "hsc/protocols/protocol_loader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "protocol_text.hpp"
#include "protocols_test_util.hpp"

namespace hsc::protocols {
namespace {

using test::kMinimal;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// kMinimal with a metrics section naming this RMS variant.
std::string WithRmsVariant(const std::string& variant) {
  std::string json = kMinimal;
  json.insert(json.rfind('}'), R"(, "metrics": {"rms_variant": ")" + variant + R"("})");
  return json;
}

TEST(ProtocolLoader, MigStudyHasTheGroupsAndSetsOfThePaper) {
  const Protocol p = test::LoadShipped("mig-study");
  EXPECT_EQ(p.id, "mig-study");
  EXPECT_FALSE(p.unblind_operator);
  EXPECT_EQ(p.trained_limb, Hand::kLeft);
  ASSERT_EQ(p.groups.size(), 2u);
  EXPECT_EQ(p.groups[0], (Group{"control", p.groups[0].name, 1, 10}));
  EXPECT_EQ(p.groups[1], (Group{"training", p.groups[1].name, 2, 18}));
  ASSERT_EQ(p.sessions.size(), 1u);
  ASSERT_EQ(p.sessions[0].sets.size(), 3u);
  for (const SetSpec& set : p.sessions[0].sets) EXPECT_EQ(set.trials, 30);
  EXPECT_EQ(p.timing.trial_duration_s, 30.0);
}

TEST(ProtocolLoader, OcipStudyHasTheGroupsAndSessionsOfThePaper) {
  const Protocol p = test::LoadShipped("ocip-study");
  ASSERT_EQ(p.groups.size(), 3u);
  EXPECT_EQ(p.groups[0], (Group{"training", p.groups[0].name, 3, 20}));
  EXPECT_EQ(p.groups[1], (Group{"non_training", p.groups[1].name, 3, 20}));
  EXPECT_EQ(p.groups[2], (Group{"control", p.groups[2].name, 2, 13}));
  ASSERT_EQ(p.sessions.size(), 2u);
  EXPECT_EQ(p.sessions[1].day_offset, 7);
  EXPECT_EQ(p.sessions[1].earliest_day, 6);
  EXPECT_EQ(p.sessions[1].latest_day, 8);
  for (const SessionSpec& s : p.sessions) {
    ASSERT_EQ(s.sets.size(), 1u);
    EXPECT_EQ(s.sets[0].trials, 30);
  }
}

TEST(ProtocolLoader, DemoIsOneToOneWithThreeShortSets) {
  const Protocol p = test::LoadShipped("demo");
  ASSERT_EQ(p.groups.size(), 2u);
  EXPECT_EQ(p.groups[0].ratio, 1);
  EXPECT_EQ(p.groups[1].ratio, 1);
  EXPECT_TRUE(p.unblind_operator);
  ASSERT_EQ(p.sessions.size(), 1u);
  ASSERT_EQ(p.sessions[0].sets.size(), 3u);
  for (const SetSpec& set : p.sessions[0].sets) EXPECT_EQ(set.trials, 3);
  EXPECT_EQ(p.timing.trial_duration_s, 30.0);
  EXPECT_LE(p.timing.countdown_s, 5.0);
  EXPECT_LE(p.timing.rest_between_trials_s, 5.0);
  EXPECT_LE(p.timing.rest_between_sets_s, 10.0);
}

TEST(ProtocolLoader, ShippedProtocolsPinDownTheDesignDefaults) {
  for (const char* name : {"mig-study", "ocip-study", "demo"}) {
    const Protocol p = test::LoadShipped(name);
    EXPECT_EQ(p.task, TaskSettings{}) << name;
    EXPECT_EQ(p.controller, core::NominalControllerDefaults(core::Coupling::kPaper)) << name;
    EXPECT_EQ(p.metrics, core::MetricParams{}) << name;
    EXPECT_EQ(p.eligibility, EligibilityCriteria{}) << name;
  }
}

TEST(ProtocolLoader, ShippedFilesStateEverySetting) {
  // "A protocol pins down everything a trial does": the shipped files write every section out
  // instead of relying on the loader's defaults.
  for (const char* name : {"mig-study", "ocip-study", "demo"}) {
    const std::string text =
        ReadText(test::SourcePath(std::string("assets/protocols/") + name + ".json"));
    for (const char* key : {"\"task\"",
                            "\"coupling\"",
                            "\"gravity_mps2\"",
                            "\"length_m\"",
                            "\"mass_kg\"",
                            "\"damping\"",
                            "\"u_sat_mps2\"",
                            "\"initial_theta_rad\"",
                            "\"controller\"",
                            "\"filter_period_s\"",
                            "\"horizon_s\"",
                            "\"gamma\"",
                            "\"beta\"",
                            "\"lambda0_s\"",
                            "\"omega\"",
                            "\"k_max\"",
                            "\"q_diag\"",
                            "\"r\"",
                            "\"enter_abs_theta_rad\"",
                            "\"exit_abs_theta_dot_radps\"",
                            "\"metrics\"",
                            "\"success_region\"",
                            "\"ergodic\"",
                            "\"pra_deadband_mps2\"",
                            "\"rms_variant\"",
                            "\"eligibility\"",
                            "\"dominant_hand\"",
                            "\"unblind_operator\""}) {
      EXPECT_NE(text.find(key), std::string::npos) << name << " lacks " << key;
    }
  }
}

TEST(ProtocolLoader, AbsentSectionsTakeTheDefaults) {
  const Protocol p = ParseProtocol(kMinimal, "minimal.json");
  EXPECT_EQ(p.id, "minimal");
  EXPECT_EQ(p.version, "0.1");
  EXPECT_EQ(p.consent_form_version, "form-7");
  EXPECT_FALSE(p.unblind_operator);
  EXPECT_EQ(p.trained_limb, Hand::kLeft);
  EXPECT_TRUE(p.assistance.empty());
  EXPECT_TRUE(p.stratification.empty());
  EXPECT_EQ(p.task, TaskSettings{});
  EXPECT_EQ(p.controller, core::NominalControllerDefaults(core::Coupling::kPaper));
  EXPECT_EQ(p.metrics, core::MetricParams{});
  EXPECT_EQ(p.eligibility, EligibilityCriteria{});
  EXPECT_EQ(p.timing, (Timing{20.0, 2.0, 4.0, 40.0}));
  EXPECT_EQ(p.sessions[0].sets[0], (SetSpec{"only", 4}));
}

// A default is core's, for the task's coupling: the physical coupling's SAC horizon is 2 s.
TEST(ProtocolLoader, AnOmittedControllerFieldTakesCoresDefaultForTheCoupling) {
  std::string text = kMinimal;
  text.insert(text.rfind('}'), R"(, "task": {"coupling": "physical"},
    "controller": {"sac": {"gamma": -8}})");
  const Protocol p = ParseProtocol(text, "physical.json");
  core::NominalControllerParams expected =
      core::NominalControllerDefaults(core::Coupling::kPhysical);
  expected.sac.gamma = -8.0;
  EXPECT_EQ(p.controller, expected);
  EXPECT_EQ(p.controller.sac.horizon_s, 2.0);
}

// The file's k_max is the last line-search step; core counts the durations k = 0 … k_max. The
// LQR has no weights of its own in the file: it takes SAC's running cost.
TEST(ProtocolLoader, TheLineSearchCountsKMaxPlusOneDurationsAndTheLqrTakesTheCostsWeights) {
  std::string text = kMinimal;
  text.insert(text.rfind('}'), R"(, "controller": {"sac": {"k_max": 0, "q_diag": [1, 2, 3, 4],
    "r": 5}})");
  const Protocol p = ParseProtocol(text, "k.json");
  EXPECT_EQ(p.controller.sac.line_search_steps, 1);
  EXPECT_EQ(p.controller.cost.q_theta, 1.0);
  EXPECT_EQ(p.controller.cost.q_cart_vel, 4.0);
  EXPECT_EQ(p.controller.lqr, (core::LqrParams{1.0, 2.0, 3.0, 4.0, 5.0}));
}

// The metrics are sampled once per filter period: the protocol states the period once.
TEST(ProtocolLoader, TheMetricsAreSampledAtTheFilterPeriod) {
  std::string text = kMinimal;
  text.insert(text.rfind('}'), R"(, "controller": {"filter_period_s": 0.02})");
  EXPECT_EQ(ParseProtocol(text, "p.json").metrics.sample_period_s, 0.02);
}

// Core's parser reads every enumeration, so a file spells each value as stored trials do; the
// error names the field, the text and the accepted values.
TEST(ProtocolLoader, TheRmsVariantIsSpelledAsStoredTrialsSpellItAndTheOldSpellingIsRefused) {
  EXPECT_EQ(ParseProtocol(WithRmsVariant("angle-only"), "p.json").metrics.rms_variant,
            core::RmsVariant::kAngleOnly);
  EXPECT_EQ(ParseProtocol(WithRmsVariant("full-state"), "p.json").metrics.rms_variant,
            core::RmsVariant::kFullState);
  for (const std::string old : {"angle", "full_state"}) {
    EXPECT_EQ(test::LoadError(WithRmsVariant(old)),
              "p.json: /metrics/rms_variant: expected one of angle-only, full-state, got \"" + old +
                  "\"");
  }
}

// A study's stored copy is the text it was created with (its SHA-256 is the study's): the
// spellings files used before the format took core's still mean what they meant there, and
// only there.
TEST(ProtocolLoader, AStudysStoredCopyReadsTheRetiredRmsSpellingsAsWhatTheyMeant) {
  const auto stored = [](const std::string& variant) {
    return ParseProtocol(WithRmsVariant(variant), "study s", ProtocolOrigin::kStoredStudy);
  };
  EXPECT_EQ(stored("angle").metrics.rms_variant, core::RmsVariant::kAngleOnly);
  EXPECT_EQ(stored("full_state").metrics.rms_variant, core::RmsVariant::kFullState);
  EXPECT_EQ(stored("angle-only").metrics.rms_variant, core::RmsVariant::kAngleOnly);
  EXPECT_EQ(stored("angle"), stored("angle-only"));
  try {
    stored("angles");
    FAIL() << "loaded";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(std::string(e.what()),
              "study s: /metrics/rms_variant: expected one of angle-only, full-state, got "
              "\"angles\"");
  }
}

TEST(ProtocolLoader, ReadsEveryFieldIntoItsPlace) {
  const std::string text = R"({
    "format": "hsc-protocol/1", "id": "full", "name": "Full", "version": "2",
    "consent_form_version": "f", "unblind_operator": true, "trained_limb": "right",
    "groups": [{"id": "x", "name": "X", "ratio": 2, "target": 5},
               {"id": "y", "name": "Y", "ratio": 1, "target": 3}],
    "sessions": [{"id": "d0", "day_offset": 0, "window": {"earliest_day": 0, "latest_day": 0},
                  "sets": [{"id": "p", "trials": 1}]},
                 {"id": "d14", "day_offset": 14, "window": {"earliest_day": 12, "latest_day": 17},
                  "sets": [{"id": "q", "trials": 2}, {"id": "r", "trials": 3}]}],
    "timing": {"trial_duration_s": 31, "countdown_s": 1.5, "rest_between_trials_s": 2.5,
               "rest_between_sets_s": 99},
    "assistance": [
      {"group": "x", "session": "d14", "set": "r",
       "criterion": {"type": "ocip", "gamma_rad": 1.0, "indifference_deadband_mps2": 0.25},
       "shadow": {"type": "mig", "nominal": "controller"}},
      {"group": "y", "session": "d0", "set": "p", "criterion": {"type": "mig"}}],
    "stratification": [{"id": "sex", "levels": ["female", "male"]},
                       {"id": "site", "levels": ["north", "south", "east"]}],
    "eligibility": {"age_min_years": 21, "age_max_years": 65, "dominant_hand": "any",
                    "exclude_upper_limb_impairment": false, "exclude_cognitive_impairment": false},
    "task": {"coupling": "physical", "gravity_mps2": 9.8, "length_m": 1.5, "mass_kg": 0.2,
             "damping": 0.05, "u_sat_mps2": 15, "initial_theta_rad": -3.0,
             "track_half_length_m": 4, "cart_per_arm": 8},
    "controller": {"filter_period_s": 0.01,
                   "sac": {"horizon_s": 2.0, "gamma": -5, "beta": 1.2, "lambda0_s": 0.4,
                           "omega": 0.5, "k_max": 4, "q_diag": [100, 1, 20, 2], "r": 0.5},
                   "lqr_handover": {"enter_abs_theta_rad": 0.1, "enter_abs_theta_dot_radps": 0.5,
                                    "exit_abs_theta_rad": 0.3, "exit_abs_theta_dot_radps": 1.5}},
    "metrics": {"success_region": {"abs_theta_rad": 0.2, "abs_theta_dot_radps": 0.7},
                "ergodic": {"k": 8, "theta_dot_limit_radps": 12}, "pra_deadband_mps2": 0.3,
                "rms_variant": "full-state"}
  })";
  const Protocol p = ParseProtocol(text, "full.json");
  EXPECT_TRUE(p.unblind_operator);
  EXPECT_EQ(p.trained_limb, Hand::kRight);
  EXPECT_EQ(p.sessions[1], (SessionSpec{"d14", 14, 12, 17, {SetSpec{"q", 2}, SetSpec{"r", 3}}}));
  EXPECT_EQ(p.timing, (Timing{31.0, 1.5, 2.5, 99.0}));
  ASSERT_EQ(p.assistance.size(), 2u);
  const AssistanceSettings& a = p.assistance[0].assistance;
  EXPECT_EQ(a.criterion, (core::CriterionParams{core::CriterionKind::kOcip, core::MigNominal::kZero,
                                                1.0, true, 0.25}));
  ASSERT_TRUE(a.shadow.has_value());
  EXPECT_EQ(a.shadow->kind, core::CriterionKind::kMig);
  EXPECT_EQ(a.shadow->mig_nominal, core::MigNominal::kController);
  EXPECT_EQ(p.assistance[1].assistance.criterion.kind, core::CriterionKind::kMig);
  EXPECT_EQ(p.assistance[1].assistance.criterion.mig_nominal, core::MigNominal::kZero);
  EXPECT_FALSE(p.assistance[1].assistance.shadow.has_value());
  EXPECT_EQ(p.stratification[1], (StratificationFactor{"site", {"north", "south", "east"}}));
  EXPECT_EQ(p.eligibility, (EligibilityCriteria{21, 65, HandRequirement::kAny, false, false}));
  EXPECT_EQ(p.task, (TaskSettings{-3.0, 4.0, 8.0}));
  EXPECT_EQ(p.controller.model,
            (core::CartPendulumParams{9.8, 1.5, 0.2, 0.05, core::Coupling::kPhysical, 15.0}));
  EXPECT_EQ(p.controller.period_s, 0.01);
  // horizon, steps per period (core's), γ, β, λ0, ω, k_max + 1 durations
  EXPECT_EQ(p.controller.sac, (core::SacParams{2.0, 1, -5.0, 1.2, 0.4, 0.5, 5}));
  EXPECT_EQ(p.controller.cost, (core::CostParams{100.0, 1.0, 20.0, 2.0, 0.5, 0.0, 0.0, 0.0, 0.0}));
  EXPECT_EQ(p.controller.lqr, (core::LqrParams{100.0, 1.0, 20.0, 2.0, 0.5}));
  EXPECT_EQ(p.controller.handover, (core::HandoverParams{0.1, 0.5, 0.3, 1.5}));
  // period (the filter's), region, RMS, K, θ range (core's), θ̇ range, PRA dead-band
  EXPECT_EQ(p.metrics, (core::MetricParams{0.01, 0.2, 0.7, core::RmsVariant::kFullState, 8,
                                           std::numbers::pi, 12.0, 0.3}));
}

TEST(ProtocolLoader, EveryBrokenFileFailsWithItsExactError) {
  const std::filesystem::path folder = test::SourcePath("tests/protocols/bad");
  int checked = 0;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const std::filesystem::path& path : files) {
    if (path.extension() != ".json") continue;
    std::filesystem::path expected_path = path;
    expected_path.replace_extension(".expected");
    ASSERT_TRUE(std::filesystem::exists(expected_path)) << expected_path;
    std::string expected = ReadText(expected_path.string());
    while (!expected.empty() && expected.back() == '\n') expected.pop_back();
    try {
      LoadProtocolFile(path.string());
      ADD_FAILURE() << path << " loaded";
    } catch (const ProtocolError& e) {
      EXPECT_EQ(std::string(e.what()), path.string() + ": " + expected) << path.filename();
      EXPECT_EQ(e.source(), path.string());
      EXPECT_EQ(expected.rfind(e.pointer().empty() ? "(document)" : e.pointer(), 0), 0u)
          << path.filename();
    }
    ++checked;
  }
  EXPECT_GE(checked, 40);
}

TEST(ProtocolLoader, EachBrokenFileDiffersFromAValidOneInOnePlace) {
  // The broken files are variations of one valid protocol: the base itself must load, so each
  // failure is caused by its own mutation.
  const std::string base = ReadText(test::SourcePath("tests/protocols/bad/valid-base.json.txt"));
  EXPECT_NO_THROW(ParseProtocol(base, "valid-base"));
}

TEST(ProtocolLoader, AnUnreadableFileNamesItsPath) {
  try {
    LoadProtocolFile("/nonexistent/protocol.json");
    FAIL() << "loaded";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.source(), "/nonexistent/protocol.json");
    EXPECT_NE(std::string(e.what()).find("expected a readable file"), std::string::npos);
  }
}

TEST(ProtocolLoader, ErrorTextIsSourcePointerAndMessage) {
  const ProtocolError e("f.json", "/a/b", "expected x, got y");
  EXPECT_EQ(std::string(e.what()), "f.json: /a/b: expected x, got y");
  EXPECT_EQ(e.message(), "expected x, got y");
}

}  // namespace
}  // namespace hsc::protocols
