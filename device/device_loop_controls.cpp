#include <cmath>
#include <cstdio>

#include "hsc/device/detail/fixed_text.hpp"
#include "hsc/device/device_loop.hpp"

// What the loop takes from the host (ARCHITECTURE §4): filter commands (sequence, mode, the
// filter's decision; they feed the watchdog) and controls (enable, disable, settings, zeroing,
// e-stop, reset), each acknowledged by its id.

namespace hsc::device {

using detail::CopyText;

void DeviceLoop::DrainInputs(bool real_time) {
  QueuedControl queued;
  while (controls_.TryPop(&queued)) ApplyControl(queued);
  if (!real_time) return;
  FilterCommand command;
  while (commands_.TryPop(&command)) ApplyFilterCommand(command);
  core::TaskState state;
  if (participants_ != nullptr && task_states_.TryReadNew(&state)) {
    participants_->ObserveTaskState(state);
  }
}

bool DeviceLoop::ApplyFilterCommand(const FilterCommand& command) {
  const auto mode = static_cast<std::uint8_t>(command.mode);
  // A decision the device cannot carry out (an unknown one, an input that is not finite or
  // beyond ±u_sat) makes the whole command invalid: ignored, so it does not feed the watchdog.
  const bool decision_valid =
      static_cast<std::uint8_t>(command.action) <=
          static_cast<std::uint8_t>(core::FilterAction::kReplace) &&
      std::isfinite(command.u_applied_mps2) &&
      std::abs(command.u_applied_mps2) <= config_.task.u_sat_mps2 * (1.0 + 1e-12);
  if (command.seq <= last_seq_ || mode > static_cast<std::uint8_t>(FilterMode::kRehome) ||
      !decision_valid) {
    ++counters_.commands_ignored;
    return false;
  }
  last_seq_ = command.seq;
  last_applied_seq_.store(command.seq, std::memory_order_release);
  ++counters_.commands_applied;
  if (mode_ == DeviceMode::kEnabled) {
    const std::int64_t gap = DeviceTimeNs() - device_lease_.last_feed_ns();
    if (gap > command_gap_max_ns_.load(std::memory_order_relaxed)) {
      command_gap_max_ns_.store(gap, std::memory_order_relaxed);
    }
  }
  FeedLeases();
  if (command.mode == FilterMode::kRehome && filter_mode_ != FilterMode::kRehome) {
    rehome_done_ = false;
  }
  // The first tick in trial mode is the trial's first: the participant hears of it before.
  if (participants_ != nullptr && command.mode == FilterMode::kTrial &&
      filter_mode_ != FilterMode::kTrial) {
    participants_->ObserveTrialStart();
  }
  filter_mode_ = command.mode;
  action_ = command.action;
  u_applied_mps2_ = command.u_applied_mps2;
  // Lockstep: the state on display is a new frame for the participant only when a period runs;
  // a step of no ticks (the app holding the device while its storage is full) shows nothing new.
  if (config_.clock_mode == ClockMode::kLockstep && participants_ != nullptr &&
      command.ticks_to_advance > 0) {
    participants_->ObserveTaskState(command.task_state);
  }
  return true;
}

void DeviceLoop::ApplyControl(const QueuedControl& queued) {
  const DeviceControl& c = queued.control;
  if (queued.refused_by_host) {
    Acknowledge(c.command_id, false, queued.reason.data());
    return;
  }
  char why[160];
  switch (c.kind) {
    case ControlKind::kEnable:
      if (mode_ == DeviceMode::kSafeHold) {
        std::snprintf(why, sizeof why, "enable: latched fault (%.120s); reset first",
                      fault_reason_.data());
        Acknowledge(c.command_id, false, why);
        return;
      }
      // An enable period starts a new command sequence: an app that restarted (or a new
      // session's link) counts from 1 again, and only commands after this enable count.
      if (mode_ != DeviceMode::kEnabled) last_seq_ = 0;
      mode_ = DeviceMode::kEnabled;
      break;
    case ControlKind::kDisable:
      if (mode_ == DeviceMode::kEnabled) mode_ = DeviceMode::kDisabled;
      // A disable ends the enable period: the next app (or session) counts its commands from
      // 1 again, also those it steps a disabled lockstep device with (e.g. while zeroing).
      last_seq_ = 0;
      break;
    case ControlKind::kSetInertia:
      if (mode_ == DeviceMode::kEnabled) {
        Acknowledge(c.command_id, false, "set inertia: only while disabled (disable first)");
        return;
      }
      if (auto refusal = CheckInertia(config_.hardware, c.inertia_kg)) {
        std::snprintf(why, sizeof why, "set inertia: %s", refusal->c_str());
        Acknowledge(c.command_id, false, why);
        return;
      }
      config_.inertia_kg = c.inertia_kg;
      effective_mass_kg_ = config_.arm_mass_kg + config_.inertia_kg;
      decay_ = std::exp(-config_.damping_nspm * config_.period_s / effective_mass_kg_);
      break;
    case ControlKind::kSetLimits:
      if (!SetWorkspace(c, "set limits", config_.hardware.shoulder_m, c.limits)) return;
      break;
    case ControlKind::kSetArmMass:
      if (mode_ == DeviceMode::kEnabled) {
        Acknowledge(c.command_id, false, "set arm mass: only while disabled (disable first)");
        return;
      }
      if (auto refusal = CheckArmMass(config_, c.arm_mass_kg)) {
        std::snprintf(why, sizeof why, "set arm mass: %s", refusal->c_str());
        Acknowledge(c.command_id, false, why);
        return;
      }
      config_.arm_mass_kg = c.arm_mass_kg;
      effective_mass_kg_ = config_.arm_mass_kg + config_.inertia_kg;
      decay_ = std::exp(-config_.damping_nspm * config_.period_s / effective_mass_kg_);
      break;
    case ControlKind::kSetShoulder:
      if (!SetWorkspace(c, "set shoulder", c.shoulder_m, config_.limits)) return;
      break;
    case ControlKind::kSetWorkspace:
      if (!SetWorkspace(c, "set workspace", c.shoulder_m, c.limits)) return;
      break;
    case ControlKind::kZeroSensor:
      if (mode_ == DeviceMode::kEnabled && filter_mode_ == FilterMode::kTrial) {
        Acknowledge(c.command_id, false, "zero sensor: not during a trial");
        return;
      }
      zero_accumulator_n_ = {0.0, 0.0, 0.0};
      zero_ticks_taken_ = 0;
      zero_ticks_left_ = config_.zero_sensor_ticks;
      break;
    case ControlKind::kEStop:
      // Stop now: the velocity command of this very tick is zero.
      std::snprintf(why, sizeof why, "e-stop (command %llu)",
                    static_cast<unsigned long long>(c.command_id));
      estopped_ = true;
      v_mps_ = {0.0, 0.0, 0.0};
      Latch(kFaultEStop, why);
      break;
    case ControlKind::kReset:
      if (mode_ == DeviceMode::kSafeHold) mode_ = DeviceMode::kDisabled;
      latched_faults_ = kFaultNone;
      estopped_ = false;
      fault_reason_ = {};
      break;
    case ControlKind::kSetParticipantModel:
      break;  // built and handed over by PostControl
    default:
      std::snprintf(why, sizeof why, "unknown control kind %u: expected 0..%u",
                    static_cast<unsigned>(c.kind),
                    static_cast<unsigned>(ControlKind::kSetWorkspace));
      Acknowledge(c.command_id, false, why);
      return;
  }
  FeedLeases();
  Acknowledge(c.command_id, true, "");
}

bool DeviceLoop::SetWorkspace(const DeviceControl& c, const char* what,
                              const std::array<double, 3>& shoulder_m,
                              const WorkspaceLimits& limits) {
  char why[160];
  if (mode_ == DeviceMode::kEnabled) {
    std::snprintf(why, sizeof why, "%s: only while disabled (disable first)", what);
    Acknowledge(c.command_id, false, why);
    return false;
  }
  if (auto refusal = CheckWorkspace(config_, shoulder_m, limits)) {
    std::snprintf(why, sizeof why, "%s: %s", what, refusal->c_str());
    Acknowledge(c.command_id, false, why);
    return false;
  }
  if (p_m_[0] < limits.x_min_m || p_m_[0] > limits.x_max_m) {
    std::snprintf(why, sizeof why,
                  "%s: the handle at x=%.3f m is outside [%.3f, %.3f] (re-home first)", what,
                  p_m_[0], limits.x_min_m, limits.x_max_m);
    Acknowledge(c.command_id, false, why);
    return false;
  }
  config_.hardware.shoulder_m = shoulder_m;
  supervisor_.SetShoulder(shoulder_m);
  config_.limits = limits;
  supervisor_.SetLimits(limits);
  return true;
}

void DeviceLoop::Acknowledge(std::uint64_t command_id, bool ok, const char* reason) {
  last_acked_command_id_ = command_id;
  last_command_ok_ = ok;
  CopyText(&last_command_reason_, reason);
  if (!ok) ++counters_.controls_refused;
}

}  // namespace hsc::device
