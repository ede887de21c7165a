#include "hsc/protocols/detail/settings_sections.hpp"

#include <gtest/gtest.h>

#include <string>

#include "../protocol_text.hpp"

namespace hsc::protocols::detail {
namespace {

std::string Refusal(const std::string& json, bool shadow) {
  const auto refused =
      test::RefusalOf([&] { ReadCriterion(Context("c.json"), Json::parse(json), "/c", shadow); });
  return refused ? std::string(refused->what()) : "(read)";
}

TEST(SettingsSections, ACriterionTakesOnlyItsOwnParametersAndAShadowMustEvaluate) {
  const Context c("c.json");
  const core::CriterionParams ocip =
      ReadCriterion(c, Json::parse(R"({"type": "ocip", "gamma_rad": 1.0})"), "/c", false);
  EXPECT_EQ(ocip.kind, core::CriterionKind::kOcip);
  EXPECT_DOUBLE_EQ(ocip.ocip_cone_angle_rad, 1.0);
  EXPECT_FALSE(ocip.ocip_indifference_enabled);
  const core::CriterionParams mig =
      ReadCriterion(c, Json::parse(R"({"type": "mig", "nominal": "controller"})"), "/c", true);
  EXPECT_EQ(mig.mig_nominal, core::MigNominal::kController);
  EXPECT_EQ(Refusal(R"({"type": "mig", "gamma_rad": 1.0})", false),
            "c.json: /c/gamma_rad: unknown key; expected one of type, nominal");
  EXPECT_EQ(Refusal(R"({"type": "none"})", true),
            "c.json: /c/type: expected a criterion to evaluate (\"mig\" or \"ocip\"), got "
            "\"none\"");
  EXPECT_EQ(Refusal(R"({"type": "none"})", false), "(read)");
}

TEST(SettingsSections, AnOcipDeadBandGivenTurnsTheIndifferenceOnAtThatValue) {
  const Context c("c.json");
  const core::CriterionParams banded = ReadCriterion(
      c, Json::parse(R"({"type": "ocip", "indifference_deadband_mps2": 0.75})"), "/c", false);
  EXPECT_TRUE(banded.ocip_indifference_enabled);
  EXPECT_EQ(banded.ocip_indifference_mps2, 0.75);
  EXPECT_EQ(banded.ocip_cone_angle_rad, core::CriterionParams{}.ocip_cone_angle_rad);
}

TEST(SettingsSections, UnknownCriterionAndNominalTextNamesTheFieldTheTextAndTheAcceptedValues) {
  EXPECT_EQ(Refusal(R"({"type": "MIG"})", false),
            "c.json: /c/type: expected one of none, mig, ocip, got \"MIG\"");
  EXPECT_EQ(Refusal(R"({"type": "mig", "nominal": "u1"})", false),
            "c.json: /c/nominal: expected one of zero, controller, got \"u1\"");
  EXPECT_EQ(Refusal(R"({"type": 1})", false),
            "c.json: /c/type: expected one of none, mig, ocip, got 1");
}

TEST(SettingsSections, OmittedSettingsKeepCoresDefaults) {
  const Context c("s.json");
  const TaskSection task = ReadTask(c, Json::object(), "/task");
  EXPECT_EQ(task.model, core::CartPendulumParams{});
  EXPECT_EQ(task.settings, TaskSettings{});
  EXPECT_EQ(ReadMetrics(c, Json::object(), "/metrics", 1.0 / 60.0), core::MetricParams{});
  const core::NominalControllerParams k =
      ReadController(c, Json::parse(R"({"sac": {"k_max": 4}})"), "/controller", task.model);
  EXPECT_EQ(k.sac.line_search_steps, 5);
  core::NominalControllerParams expected = core::NominalControllerDefaults();
  expected.sac.line_search_steps = 5;
  EXPECT_EQ(k, expected);
  const Json no_hysteresis =
      Json::parse(R"({"lqr_handover": {"enter_abs_theta_rad": 0.5, "exit_abs_theta_rad": 0.4}})");
  const auto refused =
      test::RefusalOf([&] { ReadController(c, no_hysteresis, "/controller", task.model); });
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->pointer(), "/controller/lqr_handover/exit_abs_theta_rad");
}

TEST(SettingsSections, TheControllerHoldsTheTasksModelWithItsCouplingsDefaults) {
  const Context c("s.json");
  const TaskSection task =
      ReadTask(c, Json::parse(R"({"coupling": "physical", "length_m": 1.0})"), "/task");
  const core::NominalControllerParams k =
      ReadController(c, Json::object(), "/controller", task.model);
  EXPECT_EQ(k.model, task.model);
  EXPECT_EQ(k.model.length_m, 1.0);
  EXPECT_EQ(k.sac, core::SacDefaultsFor(core::Coupling::kPhysical));
}

TEST(SettingsSections, TheMetricsTakeTheSamplePeriodTheyAreGiven) {
  const Context c("s.json");
  const core::MetricParams m =
      ReadMetrics(c, Json::parse(R"({"rms_variant": "full-state"})"), "/metrics", 0.01);
  EXPECT_EQ(m.sample_period_s, 0.01);
  EXPECT_EQ(m.rms_variant, core::RmsVariant::kFullState);
}

TEST(SettingsSections, OnlyAStoredStudyReadsTheRetiredRmsSpellings) {
  const Json retired = Json::parse(R"({"rms_variant": "angle"})");
  EXPECT_EQ(ReadMetrics(Context("study s", true), retired, "/metrics", 0.01).rms_variant,
            core::RmsVariant::kAngleOnly);
  const auto refused =
      test::RefusalOf([&] { ReadMetrics(Context("s.json"), retired, "/metrics", 0.01); });
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(std::string(refused->what()),
            "s.json: /metrics/rms_variant: expected one of angle-only, full-state, got \"angle\"");
}

}  // namespace
}  // namespace hsc::protocols::detail
