#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "hsc/device/device_loop.hpp"

// One tick of the loop (ARCHITECTURE §4): period error, inputs and leases, the force sensor and
// zeroing, the admittance model (trial, hold, re-home), the safety constraints, and the velocity
// command. Real-time safe: it allocates and locks nothing.

namespace hsc::device {

namespace {

// The nearest float32 no larger in magnitude (a clamped force stays within its limit). A float
// rounded away from zero is not 0 (nor a NaN), so the next one towards zero is its bit pattern
// less one, whatever its sign (sign and magnitude): std::nextafter's value, without the call.
double TowardZeroFloat32(double value) {
  float rounded = static_cast<float>(value);
  if (std::abs(static_cast<double>(rounded)) > std::abs(value)) {
    rounded = std::bit_cast<float>(std::bit_cast<std::uint32_t>(rounded) - 1U);
  }
  return rounded;
}

double Norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

}  // namespace

void DeviceLoop::Step(std::int64_t deadline_ns, bool publish_status) {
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
  CheckLeases(LeaseCheck::kWithinStep);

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
  if (publish_status) {
    PublishStatus();
  } else {
    // The quantiles count ticks: the next publication refreshes them when they are due.
    --stats_refresh_countdown_;
  }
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

}  // namespace hsc::device
