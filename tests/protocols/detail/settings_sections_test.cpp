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
  const CriterionSettings ocip =
      ReadCriterion(c, Json::parse(R"({"type": "ocip", "gamma_rad": 1.0})"), "/c", false);
  EXPECT_EQ(ocip.type, CriterionType::kOcip);
  EXPECT_DOUBLE_EQ(ocip.ocip.gamma_rad, 1.0);
  const CriterionSettings mig =
      ReadCriterion(c, Json::parse(R"({"type": "mig", "nominal": "controller"})"), "/c", true);
  EXPECT_EQ(mig.mig.nominal, MigNominal::kController);
  EXPECT_EQ(Refusal(R"({"type": "mig", "gamma_rad": 1.0})", false),
            "c.json: /c/gamma_rad: unknown key; expected one of type, nominal");
  EXPECT_EQ(Refusal(R"({"type": "none"})", true),
            "c.json: /c/type: expected a criterion to evaluate (\"mig\" or \"ocip\"), got "
            "\"none\"");
  EXPECT_EQ(Refusal(R"({"type": "none"})", false), "(read)");
}

TEST(SettingsSections, OmittedSettingsKeepTheirDefaults) {
  const Context c("s.json");
  EXPECT_EQ(ReadTask(c, Json::object(), "/task"), TaskSettings{});
  EXPECT_EQ(ReadMetrics(c, Json::object(), "/metrics"), MetricSettings{});
  const ControllerSettings k =
      ReadController(c, Json::parse(R"({"sac": {"k_max": 4}})"), "/controller");
  EXPECT_EQ(k.sac.k_max, 4);
  EXPECT_EQ(k.lqr_handover, LqrHandoverSettings{});
  const Json no_hysteresis =
      Json::parse(R"({"lqr_handover": {"enter_abs_theta_rad": 0.5, "exit_abs_theta_rad": 0.4}})");
  const auto refused = test::RefusalOf([&] { ReadController(c, no_hysteresis, "/controller"); });
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->pointer(), "/controller/lqr_handover/exit_abs_theta_rad");
}

}  // namespace
}  // namespace hsc::protocols::detail
