// The set-up walk-through (ARCHITECTURE §8): each step waits for the operator unless scripted,
// then its controls must be acknowledged by the device.

#include "hsc/app/session/session_runner.hpp"

#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "hsc/app/session/detail/session_runner_parts.hpp"
#include "hsc/base/utc_time.hpp"

namespace hsc::app {

using detail::Clock;
using detail::CopyText;
using detail::Text;

std::uint64_t SessionRunner::SendControlOrThrow(const device::DeviceControl& control,
                                                const char* what) {
  // Set-up controls are idempotent, so a lost one is sent again: right after discovery the
  // device's volatile DeviceControl reader may not yet know this link's writer and miss the
  // first sample (the link only knows that its own writer matched).
  device::ControlAck ack;
  for (int attempt = 0; attempt < 3; ++attempt) {
    ack = link_.SendControl(control, options_.control_timeout);
    if (ack.result != device::LinkResult::kTimeout) break;
  }
  if (ack.result == device::LinkResult::kOk) return ack.command_id;
  std::string reason = std::string("device setup: ") + what + ": ";
  if (ack.result == device::LinkResult::kRefused) {
    reason += "refused: " + Text(ack.reason);
  } else {
    reason += device::Describe(ack.result);
  }
  throw std::runtime_error(reason);
}

SetupStepRecord SessionRunner::BeginStep(SetupStep step, bool walk_through) {
  shown_.setup_step = static_cast<int>(step);
  shown_.setup_waiting = walk_through && !options_.scripted;
  CopyText(&shown_.setup_prompt, SetupStepPrompt(step, options_.setup));
  Publish();
  SetupStepRecord record;
  record.step = step;
  record.scripted = !shown_.setup_waiting;
  // The operator confirms on the console; until then nothing is sent (the device is
  // disabled, so no watchdog needs feeding).
  while (shown_.setup_waiting) {
    OperatorIntent intent;
    while (shown_.setup_waiting && requests_.TryPop(&intent)) {
      if (intent == OperatorIntent::kConfirmSetupStep) {
        shown_.setup_waiting = false;
      } else if (intent == OperatorIntent::kQuit) {
        throw std::runtime_error(std::string("set-up stopped by the operator at step '") +
                                 SetupStepName(step) + "' (no trial ran, nothing was stored)");
      } else if (intent == OperatorIntent::kEmergencyStop) {
        device::DeviceControl control;
        control.kind = device::ControlKind::kEStop;
        link_.SendControl(control, options_.control_timeout);
      }
    }
    if (!link_.Health().connected) {
      throw std::runtime_error(std::string("device lost during the set-up step '") +
                               SetupStepName(step) + "'");
    }
    if (shown_.setup_waiting) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Publish();
  record.confirmed_at_utc = base::FormatUtc(base::NowUtc());
  return record;
}

void SessionRunner::EndStep(SetupReport* report, SetupStepRecord record,
                            const device::DeviceStatus& status) {
  record.acknowledged_at_utc = base::FormatUtc(base::NowUtc());
  record.values_json = DeviceReportedJson(record.step, status);
  report->steps.push_back(std::move(record));
}

void SessionRunner::WaitForZeroing(std::uint64_t zero_count_before) {
  // The device averages the relaxed arm's force over its zeroing ticks after acknowledging
  // the command; the offset is known once its status counts the zeroing done. A lockstep
  // device only ticks when stepped: it is stepped (disabled, idle) 16 ticks at a time for as
  // many steps as cover the ticks the zeroing needs, counted here from the status that shows
  // it begun. Stepping until a status shows it done instead would, over DDS, sometimes send one
  // step more (that status can arrive after the next step has gone), and a step more or less
  // before the first trial shifts every random stream of the simulated session after it.
  constexpr std::uint32_t kTicksAStep = 16;
  const Clock::time_point give_up = Clock::now() + options_.control_timeout;
  const auto check_time = [&] {
    if (Clock::now() > give_up) {
      throw std::runtime_error(
          "device setup: zero the force sensor: the device did not report "
          "the zeroing done within " +
          std::to_string(options_.control_timeout.count()) + " ms");
    }
  };
  const auto done = [&](const device::DeviceStatus& status) {
    return status.zero_count > zero_count_before && !status.zeroing();
  };
  // Steps a lockstep device by `ticks` (0: feeds its lease, runs nothing).
  const auto step = [&](std::uint32_t ticks) {
    device::FilterCommand command;
    command.seq = ++seq_;
    command.mode = device::FilterMode::kIdle;
    command.ticks_to_advance = ticks;
    command.task_state = displayed_;
    const device::LinkResult result = link_.Step(command, &batch_, options_.step_timeout);
    if (result != device::LinkResult::kOk && result != device::LinkResult::kTimeout) {
      throw std::runtime_error(std::string("device setup: zero the force sensor: lockstep step ") +
                               device::Describe(result));
    }
  };
  const auto pause = [&] {
    if (link_.lockstep()) {
      step(0);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  };
  if (link_.lockstep()) {
    std::uint32_t ticks_needed = 0;
    while (true) {
      const device::DeviceStatus status = link_.Status();
      if (done(status)) return;
      if (status.zeroing()) {
        ticks_needed = status.zero_ticks_left;
        break;
      }
      check_time();
      pause();
    }
    for (std::uint32_t run = 0; run < ticks_needed; run += kTicksAStep) step(kTicksAStep);
  }
  while (!done(link_.Status())) {
    check_time();
    pause();
  }
}

void SessionRunner::SetUpDevice(bool enable, bool walk_through) {
  const DeviceSetup& setup = options_.setup;
  device::DeviceControl control;
  // Settings are accepted only while disabled.
  control.kind = device::ControlKind::kDisable;
  SendControlOrThrow(control, "disable");
  SetupReport report;
  report.requested = setup;
  // A fault latched before this session by a station that died or stalled (no command, no step
  // request: the device's own leases) is cleared here, recorded with the set-up and shown; it
  // says nothing about this participant. Any other latched fault (an e-stop, a sensor) stays
  // for the operator to clear at the device.
  const device::DeviceStatus before = link_.Status();
  if (before.mode == device::DeviceMode::kSafeHold) {
    constexpr std::uint32_t kLeftByAStation =
        device::kFaultWatchdog | device::kFaultLockstepDeadline;
    const std::string reason = Text(before.fault_reason);
    if ((before.latched_faults & ~kLeftByAStation) != 0) {
      throw std::runtime_error(
          "device setup: the device holds a latched fault from before this "
          "session (" +
          reason + "); clear it at the device, then start again");
    }
    control = {};
    control.kind = device::ControlKind::kReset;
    SendControlOrThrow(control, "reset a fault left before this session");
    report.fault_cleared = reason;
    SetMessage("device: cleared a fault left before this session (" + reason + ")");
  }
  if (!setup.participant_spec.empty()) {
    control = {};
    control.kind = device::ControlKind::kSetParticipantModel;
    if (setup.participant_spec.size() >= control.participant_spec.size()) {
      throw std::invalid_argument("participant model spec is longer than " +
                                  std::to_string(control.participant_spec.size() - 1) +
                                  " characters");
    }
    std::memcpy(control.participant_spec.data(), setup.participant_spec.data(),
                setup.participant_spec.size());
    SendControlOrThrow(control, "set participant model");
  }

  SetupStepRecord step = BeginStep(SetupStep::kZeroSensor, walk_through);
  if (setup.zero_sensor) {
    const std::uint64_t zeroings = link_.Status().zero_count;
    control = {};
    control.kind = device::ControlKind::kZeroSensor;
    step.command_ids.push_back(SendControlOrThrow(control, "zero the force sensor"));
    WaitForZeroing(zeroings);
    report.sensor_zeroed = true;
    report.force_offset_n = link_.Status().force_offset_n;
  }
  EndStep(&report, std::move(step), link_.Status());

  step = BeginStep(SetupStep::kArmModel, walk_through);
  control = {};
  control.kind = device::ControlKind::kSetArmMass;
  control.arm_mass_kg = setup.arm_mass_kg;
  step.command_ids.push_back(SendControlOrThrow(control, "set arm mass"));
  control = {};
  control.kind = device::ControlKind::kSetInertia;
  control.inertia_kg = setup.inertia_kg;
  step.command_ids.push_back(SendControlOrThrow(control, "set inertia"));
  EndStep(&report, std::move(step), link_.Status());

  // The shoulder and the limits in one control: the device checks them as a pair (the limits
  // against the workspace about this shoulder), never either against the other's old value.
  step = BeginStep(SetupStep::kWorkspace, walk_through);
  control = {};
  control.kind = device::ControlKind::kSetWorkspace;
  control.shoulder_m = setup.shoulder_m;
  control.limits = setup.limits;
  step.command_ids.push_back(SendControlOrThrow(control, "set shoulder and limits"));
  EndStep(&report, std::move(step), link_.Status());

  step = BeginStep(SetupStep::kDisplayCheck, walk_through);
  EndStep(&report, std::move(step), link_.Status());

  const device::DeviceStatus status = link_.Status();
  DeviceSetup& acknowledged = report.acknowledged;
  acknowledged = setup;
  acknowledged.arm_mass_kg = status.arm_mass_kg;
  acknowledged.inertia_kg = status.inertia_kg;
  acknowledged.shoulder_m = status.shoulder_m;
  acknowledged.limits = status.limits;
  report.incarnation_id = link_.Health().incarnation_id;
  report.filter_thread = setup_report_.filter_thread;
  shown_.setup_step = kSetupStepCount;
  shown_.setup_waiting = false;
  CopyText(&shown_.setup_prompt, "");
  if (walk_through) {
    setup_report_ = report;
    if (options_.on_setup) options_.on_setup(setup_report_);
  } else if (options_.on_setup_reapplied) {
    options_.on_setup_reapplied(report, incarnation_);
  }
  if (enable) {
    control = {};
    control.kind = device::ControlKind::kEnable;
    SendControlOrThrow(control, "enable");
  }
  incarnation_ = link_.Health().incarnation_id;
  needs_setup_ = false;
  faulted_device_ = false;
}

}  // namespace hsc::app
