#include "hsc/app/session/session_setup.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace hsc::app {
namespace {

std::string ErrorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SessionSetup, ParsesTheShoulderAndTheLimitsOrNamesTheOptionAndTheExpectedForm) {
  EXPECT_EQ(ParseShoulder("0.01,-0.3,0.02"), (std::array<double, 3>{0.01, -0.3, 0.02}));
  EXPECT_EQ(ParseLimits("-0.4, 0.35"), (std::pair<double, double>{-0.4, 0.35}));
  for (const char* bad : {"", "1,2", "1,2,3,4", "1,,3", "1,2,3,", "a,b,c", "1,2,inf", "1,2,3x"}) {
    const std::string why = ErrorOf([&] { ParseShoulder(bad); });
    EXPECT_NE(why.find("--shoulder '" + std::string(bad) + "'"), std::string::npos) << why;
    EXPECT_NE(why.find("X,Y,Z"), std::string::npos) << why;
  }
  for (const char* bad : {"0.4", "-0.1,0.2,0.3", "left,right", "nan,0.2"}) {
    const std::string why = ErrorOf([&] { ParseLimits(bad); });
    EXPECT_NE(why.find("--limits '" + std::string(bad) + "'"), std::string::npos) << why;
    EXPECT_NE(why.find("LEFT,RIGHT"), std::string::npos) << why;
  }
}

TEST(SessionSetup, ValidationNamesTheValueAndTheAcceptedRange) {
  EXPECT_TRUE(ErrorOf([] { ValidateDeviceSetup(DeviceSetup{}); }).empty());
  DeviceSetup setup;
  setup.arm_mass_kg = 21.0;
  EXPECT_EQ(ErrorOf([&] { ValidateDeviceSetup(setup); }),
            "--arm-mass-kg 21: expected in (0, 20] kg");
  setup = {};
  setup.inertia_kg = 51.0;
  EXPECT_EQ(ErrorOf([&] { ValidateDeviceSetup(setup); }),
            "--inertia-kg 51: expected in [0, 50] kg");
  setup = {};
  setup.shoulder_m = {0.0, -0.7, 0.0};
  EXPECT_NE(ErrorOf([&] { ValidateDeviceSetup(setup); }).find("within the reach of 0.6 m"),
            std::string::npos);
  setup = {};
  setup.limits.x_min_m = 0.0;
  EXPECT_NE(ErrorOf([&] { ValidateDeviceSetup(setup); }).find("expected LEFT < 0 < RIGHT"),
            std::string::npos);
}

TEST(SessionSetup, TheSetupJsonHoldsTheAcknowledgedValuesAndEveryStep) {
  SetupReport report;
  report.acknowledged.arm_mass_kg = 2.5;
  report.acknowledged.inertia_kg = 6.0;
  report.acknowledged.shoulder_m = {0.0, -0.25, 0.0};
  report.acknowledged.limits.x_min_m = -0.3;
  report.sensor_zeroed = true;
  report.force_offset_n = {0.5, -0.25, 2.0};
  report.incarnation_id = 77;
  SetupStepRecord step;
  step.step = SetupStep::kArmModel;
  step.scripted = false;
  step.command_ids = {4, 5};
  step.values_json = R"({"arm_mass_kg":2.5,"inertia_kg":6.0})";
  report.steps.push_back(step);
  const nlohmann::json j = nlohmann::json::parse(SetupJson(report, {{"display", "window"}}));
  EXPECT_EQ(j["display"], "window");
  EXPECT_EQ(j["arm_mass_kg"], 2.5);
  EXPECT_EQ(j["inertia_kg"], 6.0);
  EXPECT_EQ(j["shoulder_m"][1], -0.25);
  EXPECT_EQ(j["limits"]["x_min_m"], -0.3);
  EXPECT_EQ(j["force_offset_n"][2], 2.0);
  EXPECT_EQ(j["device_incarnation"], "77");
  ASSERT_EQ(j["setup_steps"].size(), 1u);
  EXPECT_EQ(j["setup_steps"][0]["step"], "arm model");
  EXPECT_EQ(j["setup_steps"][0]["scripted"], false);
  EXPECT_EQ(j["setup_steps"][0]["device_commands"][1], 5);
  EXPECT_EQ(j["setup_steps"][0]["device_reported"]["inertia_kg"], 6.0);
}

TEST(SessionSetup, TheDeviceReportedValuesOfEachStepComeFromTheStatus) {
  device::DeviceStatus status;
  status.force_offset_n = {1.0, 2.0, 3.0};
  status.zero_count = 2;
  status.arm_mass_kg = 4.0;
  status.inertia_kg = 1.5;
  status.shoulder_m = {0.1, -0.2, 0.3};
  status.limits.x_max_m = 0.25;
  const auto zero = nlohmann::json::parse(DeviceReportedJson(SetupStep::kZeroSensor, status));
  EXPECT_EQ(zero["force_offset_n"][1], 2.0);
  EXPECT_EQ(zero["zero_count"], 2);
  const auto arm = nlohmann::json::parse(DeviceReportedJson(SetupStep::kArmModel, status));
  EXPECT_EQ(arm["arm_mass_kg"], 4.0);
  EXPECT_EQ(arm["inertia_kg"], 1.5);
  const auto work = nlohmann::json::parse(DeviceReportedJson(SetupStep::kWorkspace, status));
  EXPECT_EQ(work["shoulder_m"][2], 0.3);
  EXPECT_EQ(work["limits"]["x_max_m"], 0.25);
  EXPECT_EQ(DeviceReportedJson(SetupStep::kDisplayCheck, status), "{}");
}

}  // namespace
}  // namespace hsc::app
