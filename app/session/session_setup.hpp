#pragma once

// The set-up walk-through before a session's first trial (issue: "session setup and the
// operator's record"): the steps the paper's protocol implies, in order, each confirmed by the
// operator on the console (or run from options when scripted) and each acknowledged by the
// device, with what the device reports back. The runner performs the steps
// (SessionRunner::SetUpDevice); this file holds the step list, the record the runner fills
// and the parsing/validation of the values the operator enters on the command line.

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hsc/device/messages.hpp"

namespace hsc::app {

/// The per-session device setup the operator enters (stored with the session).
struct DeviceSetup {
  double arm_mass_kg = 2.0;  ///< The participant's arm and the end effector (admittance M).
  double inertia_kg = 3.0;   ///< Operator-set virtual inertia on the cart axis.
  /// The participant's shoulder centre in the arm frame (x lateral, y forward, z up; the
  /// origin is the handle's start position), measured at the chair for each session.
  std::array<double, 3> shoulder_m{0.0, -0.3, 0.0};
  device::WorkspaceLimits limits;  ///< The investigators' limits.
  bool zero_sensor = true;         ///< Zero the force sensor with the arm relaxed.
  /// Simulated devices only: the participant model for this session ("synthetic:…",
  /// "replay:…"); empty keeps the device's own.
  std::string participant_spec;
};

/// The walk-through, in the order it runs.
enum class SetupStep : std::uint8_t {
  kZeroSensor = 0,    ///< The arm relaxed on the handle: zero the force sensor.
  kArmModel = 1,      ///< Arm mass and virtual inertia of the admittance model.
  kWorkspace = 2,     ///< Shoulder position and the investigators' workspace limits.
  kDisplayCheck = 3,  ///< The participant display is the participant's (seen from the chair).
};
inline constexpr int kSetupStepCount = 4;

/// "zero force sensor", "arm model", "workspace", "display check".
const char* SetupStepName(SetupStep step);
/// What the operator is asked before confirming the step (one console line).
std::string SetupStepPrompt(SetupStep step, const DeviceSetup& setup);

/// One step as it ran: who confirmed it, which controls the device acknowledged, and the
/// values the device reported once it had applied them.
struct SetupStepRecord {
  SetupStep step = SetupStep::kZeroSensor;
  bool scripted = false;                   ///< Run from options (no operator key).
  std::string confirmed_at_utc;            ///< When the operator confirmed (or the script ran it).
  std::string acknowledged_at_utc;         ///< When the device acknowledged the last control.
  std::vector<std::uint64_t> command_ids;  ///< DeviceControl ids the device acknowledged.
  std::string values_json = "{}";          ///< The values the device reported, a JSON object.
};

/// The whole walk-through: what was asked, what the device holds afterwards, each step.
struct SetupReport {
  DeviceSetup requested;
  DeviceSetup acknowledged;  ///< Arm mass, inertia, shoulder and limits as the device reported.
  std::array<double, 3> force_offset_n{};  ///< Measured by the zeroing (device status).
  bool sensor_zeroed = false;
  std::uint64_t incarnation_id = 0;
  std::vector<SetupStepRecord> steps;
  /// How the filter thread is scheduled: "SCHED_FIFO 60", "SCHED_OTHER (SCHED_FIFO refused:
  /// …)", or "lockstep" (no real-time path). Empty when not known.
  std::string filter_thread;
  /// The reason of a fault the device had latched before this session (a station that died or
  /// stalled) and that the set-up cleared; empty when there was none.
  std::string fault_cleared;
};

/// The values a DeviceStatus reports for a step (a JSON object): the force offset and zeroing
/// count; arm mass and inertia; shoulder and limits; nothing for the display check.
std::string DeviceReportedJson(SetupStep step, const device::DeviceStatus& status);

/// One step as a JSON object (step, scripted, times, device commands, device_reported).
std::string StepJson(const SetupStepRecord& step);

/// The session's setup JSON (storage SessionSetup::extra_json): every step and the values the
/// device acknowledged, plus `extra` members (display mode, device kind…) merged at the top.
std::string SetupJson(const SetupReport& report,
                      const std::vector<std::pair<std::string, std::string>>& extra = {});

/// "X,Y,Z" in metres. @throws std::invalid_argument naming the option and the expected form.
std::array<double, 3> ParseShoulder(const std::string& text);
/// "LEFT,RIGHT" in metres along the cart axis.
/// @throws std::invalid_argument naming the option and the expected form.
std::pair<double, double> ParseLimits(const std::string& text);

/// Checks what the app can check before asking the device (which checks its own hardware
/// limits again and has the last word). @throws std::invalid_argument naming the value and the
/// expected range.
void ValidateDeviceSetup(const DeviceSetup& setup);

}  // namespace hsc::app
