#include "hsc/app/session/trial_parameters.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace hsc::app {
namespace {

std::string StoredJson(core::Coupling coupling) {
  core::SharedControlParams control;
  control.controller.model.coupling = coupling;
  control.criterion.kind = core::CriterionKind::kMig;
  control.shadow.kind = core::CriterionKind::kOcip;
  return TrialParametersJson(control, core::MetricParams{}, RunnerTimings{}, DeviceSetup{});
}

TEST(TrialParameters, EachCouplingIsStoredByItsNameAndReadBack) {
  for (const auto& [coupling, name] : {std::pair{core::Coupling::kPaper, "paper"},
                                       std::pair{core::Coupling::kPhysical, "physical"}}) {
    const std::string json = StoredJson(coupling);
    EXPECT_EQ(nlohmann::json::parse(json).at("model").at("coupling"), name);
    const core::SharedControlParams back = SharedControlFromJson(json);
    EXPECT_EQ(back.controller.model.coupling, coupling) << name;
    EXPECT_EQ(back.criterion.kind, core::CriterionKind::kMig);
    EXPECT_EQ(back.shadow.kind, core::CriterionKind::kOcip);
  }
}

TEST(TrialParameters, AnUnknownCouplingIsAnErrorNamingTheTextAndTheAcceptedValues) {
  nlohmann::json j = nlohmann::json::parse(StoredJson(core::Coupling::kPhysical));
  j["model"]["coupling"] = "physics";
  try {
    SharedControlFromJson(j.dump());
    FAIL() << "an unknown coupling was read as a coupling";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'physics'"), std::string::npos) << what;
    EXPECT_NE(what.find("'paper'"), std::string::npos) << what;
    EXPECT_NE(what.find("'physical'"), std::string::npos) << what;
  }
}

TEST(TrialParameters, AnUnknownCriterionIsAnErrorToo) {
  nlohmann::json j = nlohmann::json::parse(StoredJson(core::Coupling::kPaper));
  j["criterion"]["kind"] = "mgi";
  EXPECT_THROW(SharedControlFromJson(j.dump()), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::app
