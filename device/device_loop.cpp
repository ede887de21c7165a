#include "hsc/device/device_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>

#include "hsc/device/participant_spec.hpp"

namespace hsc::device {

namespace {

constexpr int kStatsRefreshTicks = 100;  // quantiles refreshed at 10 Hz
constexpr int kResyncPeriods = 10;

// The nearest float32 no larger in magnitude (a clamped force stays within its limit).
double TowardZeroFloat32(double value) {
  float rounded = static_cast<float>(value);
  if (std::abs(static_cast<double>(rounded)) > std::abs(value)) {
    rounded = std::nextafter(rounded, 0.0F);
  }
  return rounded;
}

template <std::size_t N>
void CopyText(std::array<char, N>* out, const char* text) {
  std::snprintf(out->data(), N, "%s", text);
}

double Norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

}  // namespace

DeviceLoop::DeviceLoop(const DeviceConfig& config, std::uint64_t incarnation_id, ArmHardware& arm,
                       Clock& clock, Clock& wall_clock, ParticipantPort* participants)
    : config_((ValidateDeviceConfig(config), config)),
      incarnation_id_(incarnation_id),
      arm_(arm),
      clock_(clock),
      wall_clock_(wall_clock),
      participants_(participants),
      supervisor_(config.hardware, config.limits),
      p_m_(config.start_position_m),
      period_ns_(SecondsToNs(config.period_s)),
      next_deadline_ns_(clock.NowNs() + SecondsToNs(config.period_s)),
      device_lease_(SecondsToNs(config.watchdog_lease_s)),
      wall_lease_(SecondsToNs(config.lockstep_wall_lease_s)),
      period_stats_(config.period_s),
      commands_(static_cast<std::size_t>(config.command_ring_capacity)),
      controls_(static_cast<std::size_t>(config.command_ring_capacity)),
      samples_(static_cast<std::size_t>(config.sample_ring_capacity)) {
  effective_mass_kg_ = config_.arm_mass_kg + config_.inertia_kg;
  decay_ = std::exp(-config_.damping_nspm * config_.period_s / effective_mass_kg_);
  PublishStatus();
}

// --- host side ------------------------------------------------------------------------------

bool DeviceLoop::PostFilterCommand(const FilterCommand& command) {
  if (commands_.TryPush(command)) return true;
  commands_dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool DeviceLoop::PostControl(const DeviceControl& control) {
  QueuedControl queued;
  queued.control = control;
  if (control.kind == ControlKind::kSetParticipantModel) {
    const auto& spec_chars = control.participant_spec;
    const std::size_t length = strnlen(spec_chars.data(), spec_chars.size());
    const std::string_view spec(spec_chars.data(), length);
    if (participants_ == nullptr) {
      queued.refused_by_host = true;
      CopyText(&queued.reason, "set participant model: this device has no simulated arm");
    } else if (published_mode_.load(std::memory_order_acquire) == DeviceMode::kEnabled) {
      queued.refused_by_host = true;
      CopyText(&queued.reason, "set participant model: only while disabled (disable first)");
    } else {
      try {
        participants_->ReplaceParticipant(MakeParticipant(spec, ParticipantContextFor(config_)));
      } catch (const std::exception& error) {
        queued.refused_by_host = true;
        CopyText(&queued.reason, error.what());
      }
    }
  }
  if (controls_.TryPush(queued)) return true;
  controls_dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void DeviceLoop::PostTaskState(const core::TaskState& state) {
  task_states_.Publish(state);
}

std::uint32_t DeviceLoop::CollectSamples(DeviceSampleBatch* batch) {
  std::uint32_t count = 0;
  while (count < static_cast<std::uint32_t>(kMaxSamplesPerBatch) &&
         samples_.TryPop(&batch->samples[count])) {
    ++count;
  }
  batch->count = count;
  batch->incarnation_id = incarnation_id_;
  batch->seq = last_applied_seq_.load(std::memory_order_acquire);
  return count;
}

DeviceStatus DeviceLoop::Status() {
  status_out_.TryReadNew(&status_cache_);
  return status_cache_;
}

LockstepResult DeviceLoop::Lockstep(const FilterCommand& command, DeviceSampleBatch* reply) {
  LockstepResult result;
  // Samples nobody collected belong to no reply.
  DeviceSample stale;
  while (samples_.TryPop(&stale)) ++counters_.samples_dropped;
  DrainInputs(false);
  if (command.ticks_to_advance > static_cast<std::uint32_t>(kMaxSamplesPerBatch)) {
    ++counters_.commands_ignored;
  } else {
    result.applied = ApplyFilterCommand(command);
  }
  if (result.applied) {
    RunTicks(static_cast<int>(command.ticks_to_advance));
    result.ticks_run = command.ticks_to_advance;
  } else {
    CheckLeases();
    PublishStatus();
  }
  CollectSamples(reply);
  reply->seq = command.seq;
  return result;
}

void DeviceLoop::Service() {
  DrainInputs(false);
  CheckLeases();
  PublishStatus();
}

void DeviceLoop::RunFreeRunning(const std::atomic<bool>& stop, std::int64_t max_ticks) {
  next_deadline_ns_ = clock_.NowNs() + period_ns_;
  for (std::int64_t n = 0;
       !stop.load(std::memory_order_acquire) && (max_ticks <= 0 || n < max_ticks); ++n) {
    clock_.SleepUntilNs(next_deadline_ns_);
    Step(next_deadline_ns_);
    if (clock_.NowNs() - next_deadline_ns_ > kResyncPeriods * period_ns_) {
      next_deadline_ns_ = clock_.NowNs() + period_ns_;
    }
  }
}

void DeviceLoop::SetRealTimeGrant(const RealTimeGrant& grant) {
  grant_sched_fifo_ = grant.sched_fifo_granted;
  grant_mlockall_ = grant.mlockall_granted;
  PublishStatus();
}

void DeviceLoop::RunTicks(int n) {
  for (int i = 0; i < n; ++i) {
    clock_.SleepUntilNs(next_deadline_ns_);
    Step(next_deadline_ns_);
  }
}

// --- the tick -------------------------------------------------------------------------------

void DeviceLoop::Step(std::int64_t deadline_ns) {
  std::uint32_t faults = kFaultNone;
  // Period error: how late this tick started.
  const double error_s = static_cast<double>(clock_.NowNs() - deadline_ns) * 1e-9;
  period_stats_.Add(error_s);
  if (error_s > config_.period_s) {
    faults |= kFaultOverrun;
    ++counters_.overruns;
  }
  next_deadline_ns_ = deadline_ns + period_ns_;
  ++tick_;
  if (shutdown_requested_.load(std::memory_order_relaxed) && mode_ != DeviceMode::kSafeHold) {
    Latch(kFaultShutdown, "shutdown: the device process is stopping");
  }

  // Inputs (lockstep: taken by Lockstep() before the ticks), then the leases they feed.
  if (config_.clock_mode == ClockMode::kRealTime) DrainInputs(true);
  CheckLeases();

  // Sensors.
  ArmReading reading;
  arm_.Read(&reading);
  Vec3 force{};
  const std::uint32_t force_faults =
      supervisor_.FilterForce(reading.force_n, force_offset_n_, &force);
  faults |= force_faults;
  if ((force_faults & kFaultSensor) != 0) ++counters_.sensor_faults;
  // The force is used at the precision it is stored with (float32: 0.06 ppm, far finer than
  // any force sensor), so a stored trial holds exactly the forces that drove it.
  for (double& component : force) component = TowardZeroFloat32(component);
  if (zero_ticks_left_ > 0) {
    // Zeroing: average the raw force while the model ignores it.
    if ((force_faults & kFaultSensor) == 0) {
      for (int i = 0; i < 3; ++i) zero_accumulator_n_[i] += reading.force_n[i];
      ++zero_ticks_taken_;
    }
    if (--zero_ticks_left_ == 0) {
      if (zero_ticks_taken_ > 0) {
        for (int i = 0; i < 3; ++i) {
          force_offset_n_[i] = zero_accumulator_n_[i] / zero_ticks_taken_;
        }
      }
      ++zero_count_;
    }
    force = {0.0, 0.0, 0.0};
  }
  if (mode_ == DeviceMode::kEnabled &&
      !supervisor_.MeasuredInside(reading.position_m, config_.measured_position_tolerance_m)) {
    Latch(kFaultWorkspace, "measured arm position outside the workspace");
  }

  // u_user from the force as felt, whatever is done with it.
  const double v_x_before = v_mps_[0];
  const double u_user =
      config_.k_cart * (force[0] - config_.damping_nspm * v_x_before) / effective_mass_kg_;
  u_user_mps2_ = std::clamp(u_user, -config_.task.u_sat_mps2, config_.task.u_sat_mps2);

  // The model.
  if (mode_ != DeviceMode::kEnabled) {
    HoldModel(estopped_ ? HUGE_VAL : config_.hold_decel_mps2);
  } else if (filter_mode_ == FilterMode::kRehome) {
    RehomeModel();
  } else if (filter_mode_ == FilterMode::kIdle) {
    // Between trials (instructions, countdown, pause) the arm stays where re-homing left it:
    // forces are ignored, so every trial starts from the start position.
    HoldModel(config_.hold_decel_mps2);
  } else {
    UpdateModel(force);
  }
  faults |= supervisor_.Constrain(&p_m_, &v_mps_);
  a_x_mps2_ = (v_mps_[0] - v_x_before) / config_.period_s;

  // Velocity command: the model's velocity plus a position correction, never faster than
  // the hardware allows; nothing at all after an e-stop.
  Vec3 command{};
  if (!estopped_) {
    for (int i = 0; i < 3; ++i) {
      command[i] = v_mps_[i] + config_.position_gain_per_s * (p_m_[i] - reading.position_m[i]);
    }
    const double speed = Norm(command);
    if (!std::isfinite(speed)) {
      command = {0.0, 0.0, 0.0};
    } else if (speed > config_.hardware.max_speed_mps) {
      const double scale = config_.hardware.max_speed_mps / speed;
      for (double& c : command) c *= scale;
    }
  }
  arm_.CommandVelocity(command);

  EmitSample(reading.position_m, force, faults);
  PublishStatus();
}

void DeviceLoop::UpdateModel(const Vec3& force_n) {
  const double dt = config_.period_s;
  const double m = effective_mass_kg_;
  const double d = config_.damping_nspm;
  // Only trial ticks come here (idle holds, re-home re-homes): the filter's decision alone.
  const bool accepted = core::Accepted(action_);
  const double v0 = v_mps_[0];
  if (accepted) {
    // Cart axis: exact solution of M v̇ = f − D v over the tick with f held, ...
    const double f = force_n[0];
    double p1 = 0.0;
    double v1 = 0.0;
    if (d > 0.0) {
      const double v_inf = f / d;
      p1 = p_m_[0] + v_inf * dt + (v0 - v_inf) * (m / d) * (1.0 - decay_);
      v1 = v_inf + (v0 - v_inf) * decay_;
    } else {
      p1 = p_m_[0] + v0 * dt + 0.5 * (f / m) * dt * dt;
      v1 = v0 + (f / m) * dt;
    }
    // ... unless the cart would accelerate beyond ±u_sat: then it accelerates at ±u_sat, the
    // input the filter applies (the hybrid filter saturates an accepted input).
    const double limit = config_.task.u_sat_mps2 / config_.k_cart;
    const double a = (v1 - v0) / dt;
    if (std::abs(a) > limit) {
      const double held = std::copysign(limit, a);
      p1 = p_m_[0] + v0 * dt + 0.5 * held * dt * dt;
      v1 = v0 + held * dt;
    }
    p_m_[0] = p1;
    v_mps_[0] = v1;
  } else {
    // Rejected: the force is ignored; the cart accelerates at the applied input (0: velocity
    // held; the controller's u_c when the filter replaces the input).
    const double a =
        action_ == core::FilterAction::kReplace ? u_applied_mps2_ / config_.k_cart : 0.0;
    p_m_[0] += v0 * dt + 0.5 * a * dt * dt;
    v_mps_[0] = v0 + a * dt;
  }
  // y and z: stiff virtual springs about the start position (semi-implicit Euler).
  for (int i = 1; i < 3; ++i) {
    const double f = accepted ? force_n[i] : 0.0;
    const double spring = -config_.spring_stiffness_npm * (p_m_[i] - config_.start_position_m[i]);
    const double acc = (f + spring - config_.spring_damping_nspm * v_mps_[i]) / m;
    v_mps_[i] += acc * dt;
    p_m_[i] += v_mps_[i] * dt;
  }
}

void DeviceLoop::HoldModel(double decel_mps2) {
  const double dt = config_.period_s;
  const double speed = Norm(v_mps_);
  const double reduced = std::max(0.0, speed - decel_mps2 * dt);
  const double scale = speed > 0.0 ? reduced / speed : 0.0;
  for (int i = 0; i < 3; ++i) {
    const double v0 = v_mps_[i];
    v_mps_[i] = v0 * scale;
    p_m_[i] += 0.5 * (v0 + v_mps_[i]) * dt;
  }
}

void DeviceLoop::RehomeModel() {
  const double dt = config_.period_s;
  Vec3 to_start{};
  for (int i = 0; i < 3; ++i) to_start[i] = config_.start_position_m[i] - p_m_[i];
  const double distance = Norm(to_start);
  const double speed_now = Norm(v_mps_);
  if (distance <= config_.rehome_tolerance_m && speed_now <= config_.rehome_accel_mps2 * dt) {
    p_m_ = config_.start_position_m;
    v_mps_ = {0.0, 0.0, 0.0};
    rehome_done_ = true;
    return;
  }
  // Trapezoidal approach: cruise at the safe speed, brake so as to stop at the start.
  const double speed =
      std::min(config_.rehome_speed_mps, std::sqrt(2.0 * config_.rehome_accel_mps2 * distance));
  Vec3 dv{};
  for (int i = 0; i < 3; ++i) {
    const double desired = distance > 0.0 ? speed * to_start[i] / distance : 0.0;
    dv[i] = desired - v_mps_[i];
  }
  const double dv_norm = Norm(dv);
  // Faster than the safe speed (re-home asked while moving): brake as hard as a hold does.
  const double accel = speed_now > config_.rehome_speed_mps
                           ? std::max(config_.rehome_accel_mps2, config_.hold_decel_mps2)
                           : config_.rehome_accel_mps2;
  const double dv_max = accel * dt;
  const double scale = dv_norm > dv_max ? dv_max / dv_norm : 1.0;
  for (int i = 0; i < 3; ++i) {
    const double v0 = v_mps_[i];
    v_mps_[i] += dv[i] * scale;
    p_m_[i] += 0.5 * (v0 + v_mps_[i]) * dt;
  }
  // Arriving within this tick: stop at the start rather than overshoot.
  Vec3 remaining{};
  for (int i = 0; i < 3; ++i) remaining[i] = config_.start_position_m[i] - p_m_[i];
  double along = 0.0;
  for (int i = 0; i < 3; ++i) along += remaining[i] * to_start[i];
  if (along <= 0.0) {
    p_m_ = config_.start_position_m;
    v_mps_ = {0.0, 0.0, 0.0};
    rehome_done_ = true;
  }
}

void DeviceLoop::EmitSample(const Vec3& measured_m, const Vec3& force_n, std::uint32_t faults) {
  DeviceSample s;
  s.tick = tick_;
  s.time_s = static_cast<double>(tick_) * config_.period_s;
  s.p_m = p_m_[0];
  s.v_mps = v_mps_[0];
  s.a_mps2 = a_x_mps2_;
  s.measured_p_m = measured_m[0];
  s.force_n = force_n;
  s.cart_pos_m = config_.k_cart * p_m_[0];
  s.cart_vel_mps = config_.k_cart * v_mps_[0];
  s.cart_acc_mps2 = config_.k_cart * a_x_mps2_;
  s.u_user_mps2 = u_user_mps2_;
  // The force moved the model in this tick: a trial tick the filter accepted. Idle (which holds
  // the arm), re-home, disabled and safe hold ignore the force, so they say 0.
  s.accepted = mode_ == DeviceMode::kEnabled && filter_mode_ == FilterMode::kTrial &&
               core::Accepted(action_);
  s.mode = mode_;
  s.filter_mode = filter_mode_;
  s.rehome_done = filter_mode_ == FilterMode::kRehome && rehome_done_;
  s.faults = faults | latched_faults_;
  s.command_seq = last_seq_;
  if (!samples_.TryPush(s)) ++counters_.samples_dropped;
}

// --- inputs ---------------------------------------------------------------------------------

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
  const std::int64_t now_ns = clock_.NowNs();
  if (mode_ == DeviceMode::kEnabled) {
    const std::int64_t gap = now_ns - device_lease_.last_feed_ns();
    if (gap > command_gap_max_ns_.load(std::memory_order_relaxed)) {
      command_gap_max_ns_.store(gap, std::memory_order_relaxed);
    }
  }
  device_lease_.Feed(now_ns);
  wall_lease_.Feed(wall_clock_.NowNs());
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
  if (config_.clock_mode == ClockMode::kLockstep && participants_ != nullptr) {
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
      if (mode_ == DeviceMode::kEnabled) {
        Acknowledge(c.command_id, false, "set limits: only while disabled (disable first)");
        return;
      }
      if (auto refusal =
              CheckWorkspaceLimits(config_.hardware, config_.start_position_m, c.limits)) {
        std::snprintf(why, sizeof why, "set limits: %s", refusal->c_str());
        Acknowledge(c.command_id, false, why);
        return;
      }
      if (p_m_[0] < c.limits.x_min_m || p_m_[0] > c.limits.x_max_m) {
        std::snprintf(why, sizeof why,
                      "set limits: the handle at x=%.3f m is outside [%.3f, %.3f] (re-home first)",
                      p_m_[0], c.limits.x_min_m, c.limits.x_max_m);
        Acknowledge(c.command_id, false, why);
        return;
      }
      config_.limits = c.limits;
      supervisor_.SetLimits(c.limits);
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
      if (mode_ == DeviceMode::kEnabled) {
        Acknowledge(c.command_id, false, "set shoulder: only while disabled (disable first)");
        return;
      }
      if (auto refusal = CheckShoulder(config_, c.shoulder_m)) {
        std::snprintf(why, sizeof why, "set shoulder: %s", refusal->c_str());
        Acknowledge(c.command_id, false, why);
        return;
      }
      config_.hardware.shoulder_m = c.shoulder_m;
      supervisor_.SetShoulder(c.shoulder_m);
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
      std::snprintf(why, sizeof why, "unknown control kind %u: expected 0..9",
                    static_cast<unsigned>(c.kind));
      Acknowledge(c.command_id, false, why);
      return;
  }
  device_lease_.Feed(clock_.NowNs());
  wall_lease_.Feed(wall_clock_.NowNs());
  Acknowledge(c.command_id, true, "");
}

void DeviceLoop::Acknowledge(std::uint64_t command_id, bool ok, const char* reason) {
  last_acked_command_id_ = command_id;
  last_command_ok_ = ok;
  CopyText(&last_command_reason_, reason);
  if (!ok) ++counters_.controls_refused;
}

void DeviceLoop::Latch(std::uint32_t fault, const char* reason) {
  latched_faults_ |= fault;
  CopyText(&fault_reason_, reason);
  mode_ = DeviceMode::kSafeHold;
}

void DeviceLoop::CheckLeases() {
  if (mode_ != DeviceMode::kEnabled) return;
  char why[160];
  if (device_lease_.Expired(clock_.NowNs())) {
    std::snprintf(why, sizeof why, "watchdog: no valid command for %.0f ms of device time",
                  static_cast<double>(device_lease_.lease_ns()) * 1e-6);
    Latch(kFaultWatchdog, why);
  } else if (config_.clock_mode == ClockMode::kLockstep &&
             wall_lease_.Expired(wall_clock_.NowNs())) {
    std::snprintf(why, sizeof why, "lockstep: no step request for %.0f ms of wall-clock time",
                  static_cast<double>(wall_lease_.lease_ns()) * 1e-6);
    Latch(kFaultLockstepDeadline, why);
  }
}

void DeviceLoop::PublishStatus() {
  if (--stats_refresh_countdown_ <= 0) {
    stats_refresh_countdown_ = kStatsRefreshTicks;
    period_p50_s_ = period_stats_.Quantile(0.5);
    period_p99_s_ = period_stats_.Quantile(0.99);
  }
  counters_.commands_dropped = commands_dropped_.load(std::memory_order_relaxed);
  counters_.controls_dropped = controls_dropped_.load(std::memory_order_relaxed);
  DeviceStatus s;
  s.incarnation_id = incarnation_id_;
  s.mode = mode_;
  s.latched_faults = latched_faults_;
  s.last_acked_command_id = last_acked_command_id_;
  s.last_command_ok = last_command_ok_;
  s.last_command_reason = last_command_reason_;
  s.ticks = static_cast<std::uint64_t>(tick_);
  s.overruns = counters_.overruns;
  s.period_error_p50_s = period_p50_s_;
  s.period_error_p99_s = period_p99_s_;
  s.period_error_max_s = period_stats_.max_s();
  s.sched_fifo_granted = grant_sched_fifo_;
  s.mlockall_granted = grant_mlockall_;
  s.commands_ignored = counters_.commands_ignored;
  s.sensor_faults = counters_.sensor_faults;
  s.fault_reason = fault_reason_;
  s.samples_dropped = counters_.samples_dropped;
  s.arm_mass_kg = config_.arm_mass_kg;
  s.inertia_kg = config_.inertia_kg;
  s.shoulder_m = config_.hardware.shoulder_m;
  s.limits = config_.limits;
  s.zero_count = zero_count_;
  s.zeroing = zero_ticks_left_ > 0;
  s.force_offset_n = force_offset_n_;
  status_out_.Publish(s);
  published_mode_.store(mode_, std::memory_order_release);
}

}  // namespace hsc::device
