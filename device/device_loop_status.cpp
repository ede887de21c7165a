#include "hsc/device/device_loop.hpp"

// What the loop publishes (ARCHITECTURE §4): a sample per tick into the sample ring and the
// status (mode, faults, acknowledgements, timing, settings in force) into its triple buffer.

namespace hsc::device {

namespace {

constexpr int kStatsRefreshTicks = 100;  // quantiles refreshed at 10 Hz

}  // namespace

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
  s.zero_ticks_left = static_cast<std::uint32_t>(zero_ticks_left_);
  s.force_offset_n = force_offset_n_;
  status_out_.Publish(s);
  published_mode_.store(mode_, std::memory_order_release);
}

}  // namespace hsc::device
