#include "hsc/app/session/session_setup.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "hsc/device/device_config.hpp"

namespace hsc::app {
namespace {

using OrderedJson = nlohmann::ordered_json;

std::vector<double> ParseNumbers(const std::string& text, const char* option, std::size_t count,
                                 const char* form) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || part.find_first_not_of(" \t", used) != std::string::npos ||
        !std::isfinite(value)) {
      throw std::invalid_argument(std::string(option) + " '" + text + "': '" + part +
                                  "' is not a finite number; expected " + form);
    }
    values.push_back(value);
  }
  if (values.size() != count || (!text.empty() && text.back() == ',')) {
    throw std::invalid_argument(std::string(option) + " '" + text + "': expected " + form);
  }
  return values;
}

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

const char* SetupStepName(SetupStep step) {
  switch (step) {
    case SetupStep::kZeroSensor:
      return "zero force sensor";
    case SetupStep::kArmModel:
      return "arm model";
    case SetupStep::kWorkspace:
      return "workspace";
    case SetupStep::kDisplayCheck:
      return "display check";
  }
  return "set-up step";
}

std::string SetupStepPrompt(SetupStep step, const DeviceSetup& setup) {
  switch (step) {
    case SetupStep::kZeroSensor:
      return "arm relaxed, nobody pushing";
    case SetupStep::kArmModel:
      return "arm mass " + Number(setup.arm_mass_kg) + " kg, inertia " + Number(setup.inertia_kg) +
             " kg";
    case SetupStep::kWorkspace:
      return "shoulder (" + Number(setup.shoulder_m[0]) + ", " + Number(setup.shoulder_m[1]) +
             ", " + Number(setup.shoulder_m[2]) + ") m, limits " + Number(setup.limits.x_min_m) +
             " .. " + Number(setup.limits.x_max_m) + " m";
    case SetupStep::kDisplayCheck:
      return "the participant sees the instructions";
  }
  return "";
}

std::string DeviceReportedJson(SetupStep step, const device::DeviceStatus& status) {
  OrderedJson j = OrderedJson::object();
  switch (step) {
    case SetupStep::kZeroSensor:
      j["force_offset_n"] = {status.force_offset_n[0], status.force_offset_n[1],
                             status.force_offset_n[2]};
      j["zero_count"] = status.zero_count;
      break;
    case SetupStep::kArmModel:
      j["arm_mass_kg"] = status.arm_mass_kg;
      j["inertia_kg"] = status.inertia_kg;
      break;
    case SetupStep::kWorkspace:
      j["shoulder_m"] = {status.shoulder_m[0], status.shoulder_m[1], status.shoulder_m[2]};
      j["limits"] = {{"x_min_m", status.limits.x_min_m},
                     {"x_max_m", status.limits.x_max_m},
                     {"max_speed_mps", status.limits.max_speed_mps},
                     {"max_force_n", status.limits.max_force_n}};
      break;
    case SetupStep::kDisplayCheck:
      break;
  }
  return j.dump();
}

std::string StepJson(const SetupStepRecord& step) {
  const OrderedJson j = {{"step", SetupStepName(step.step)},
                         {"scripted", step.scripted},
                         {"confirmed_at", step.confirmed_at_utc},
                         {"acknowledged_at", step.acknowledged_at_utc},
                         {"device_commands", step.command_ids},
                         {"device_reported", OrderedJson::parse(step.values_json)}};
  return j.dump();
}

std::string SetupJson(const SetupReport& report,
                      const std::vector<std::pair<std::string, std::string>>& extra) {
  const DeviceSetup& a = report.acknowledged;
  OrderedJson j;
  for (const auto& [key, value] : extra) j[key] = value;
  j["arm_mass_kg"] = a.arm_mass_kg;
  j["inertia_kg"] = a.inertia_kg;
  j["shoulder_m"] = {a.shoulder_m[0], a.shoulder_m[1], a.shoulder_m[2]};
  j["limits"] = {{"x_min_m", a.limits.x_min_m},
                 {"x_max_m", a.limits.x_max_m},
                 {"max_speed_mps", a.limits.max_speed_mps},
                 {"max_force_n", a.limits.max_force_n}};
  j["force_sensor_zeroed"] = report.sensor_zeroed;
  if (report.sensor_zeroed) {
    j["force_offset_n"] = {report.force_offset_n[0], report.force_offset_n[1],
                           report.force_offset_n[2]};
  }
  j["participant_model"] = report.requested.participant_spec;
  j["device_incarnation"] = std::to_string(report.incarnation_id);
  if (!report.filter_thread.empty()) j["filter_thread"] = report.filter_thread;
  if (!report.fault_cleared.empty()) j["fault_cleared_at_setup"] = report.fault_cleared;
  OrderedJson steps = OrderedJson::array();
  for (const SetupStepRecord& step : report.steps)
    steps.push_back(OrderedJson::parse(StepJson(step)));
  j["setup_steps"] = steps;
  return j.dump();
}

std::array<double, 3> ParseShoulder(const std::string& text) {
  const std::vector<double> v = ParseNumbers(text, "--shoulder", 3, "X,Y,Z in metres");
  return {v[0], v[1], v[2]};
}

std::pair<double, double> ParseLimits(const std::string& text) {
  const std::vector<double> v = ParseNumbers(text, "--limits", 2, "LEFT,RIGHT in metres");
  return {v[0], v[1]};
}

void ValidateDeviceSetup(const DeviceSetup& setup) {
  const device::HardwareLimits hardware;
  std::ostringstream why;
  if (!(std::isfinite(setup.arm_mass_kg) && setup.arm_mass_kg > 0.0 &&
        setup.arm_mass_kg <= hardware.max_arm_mass_kg)) {
    why << "--arm-mass-kg " << setup.arm_mass_kg << ": expected in (0, " << hardware.max_arm_mass_kg
        << "] kg";
    throw std::invalid_argument(why.str());
  }
  if (!(std::isfinite(setup.inertia_kg) && setup.inertia_kg >= 0.0 &&
        setup.inertia_kg <= hardware.max_inertia_kg)) {
    why << "--inertia-kg " << setup.inertia_kg << ": expected in [0, " << hardware.max_inertia_kg
        << "] kg";
    throw std::invalid_argument(why.str());
  }
  const auto& s = setup.shoulder_m;
  const double reach = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  if (!(s[1] <= 0.0 && reach <= hardware.workspace_radius_m)) {
    why << "--shoulder " << s[0] << "," << s[1] << "," << s[2]
        << ": expected behind the handle's start position (Y <= 0) and within the reach of "
        << hardware.workspace_radius_m << " m of it (it is " << reach << " m away)";
    throw std::invalid_argument(why.str());
  }
  const device::WorkspaceLimits& l = setup.limits;
  if (!(std::isfinite(l.x_min_m) && std::isfinite(l.x_max_m) && l.x_min_m < 0.0 &&
        l.x_max_m > 0.0)) {
    why << "--limits " << l.x_min_m << "," << l.x_max_m
        << ": expected LEFT < 0 < RIGHT in metres (the start position x = 0 lies between)";
    throw std::invalid_argument(why.str());
  }
}

}  // namespace hsc::app
