#pragma once

// One filter period (ARCHITECTURE §4, "One filter period"), as a pure unit: the batch of device
// ticks run since the previous period → θ, θ̇ integrated over them (the cart part comes from the
// device) → the shared control's decision on the participant's newest input → the metric counts
// → the sample to store. The session runner (real time and lockstep, in-process sessions and
// `hsc simulate`) and the calibration harness of the participant models all run their periods
// through it. After construction nothing allocates: Step and Rest are real-time safe.
//
// A batch is a span of any device tick record with the members of `DeviceTick` below
// (core::DeviceSample, core/records/device_sample.hpp, the one the device produces, has them).

#include <concepts>
#include <cstdint>
#include <span>

#include "hsc/core/filter/shared_control.hpp"
#include "hsc/core/metrics/trial_metrics_accumulator.hpp"
#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core {

/// One device tick as the filter period reads it. Convention (shared with the device loop):
/// the tick carries the cart state at its end and the cart acceleration u held during it.
template <class T>
concept DeviceTick = requires(const T& tick) {
  { tick.cart_pos_m } -> std::convertible_to<double>;     ///< x_c at the end of the tick.
  { tick.cart_vel_mps } -> std::convertible_to<double>;   ///< ẋ_c at the end of the tick.
  { tick.cart_acc_mps2 } -> std::convertible_to<double>;  ///< u held during the tick.
  { tick.u_user_mps2 } -> std::convertible_to<double>;    ///< The participant's input.
  { tick.force_n[0] } -> std::convertible_to<double>;     ///< Handle force along the task axis.
};

/// Device ticks in filter period k: floor((k+1)·t_s/dt) − floor(k·t_s/dt), exact in integers for
/// a filter period that is a rational number of device ticks (1/60 s at 1 kHz: 16 or 17).
std::uint32_t DeviceTicksInPeriod(std::int64_t period, double filter_period_s,
                                  double device_tick_s);

struct FilterTickParams {
  CartPendulumParams model;  ///< The pendulum integrated over the device ticks.
  double device_tick_s = 1e-3;
  MetricParams metrics;  ///< metrics.sample_period_s is the filter period t_s.
};

/// What one filter period of a trial produced; maps one-to-one onto a stored sample.
struct PeriodResult {
  std::int64_t period = 0;           ///< Index of the period in the trial (0-based).
  double t_s = 0.0;                  ///< Trial time at the end of the period: (period + 1)·t_s.
  State x = State::Zero();           ///< Task state after the period's device ticks.
  double u_user = 0.0;               ///< The newest tick's input (m/s²).
  double handle_force_n = 0.0;       ///< The newest tick's handle force along the task axis.
  std::uint32_t device_ticks = 0;    ///< Ticks in the batch.
  bool criterion_evaluated = false;  ///< An applied criterion judged u_user.
  Decision decision;                 ///< Everything accepted when the trial has no control.
  MetricIncrement metrics;           ///< What the period added to the trial's metric counts.
};

/// The period as the trial metrics see it.
MetricSample ToMetricSample(const PeriodResult& period);

class FilterTick {
 public:
  /// Validates and sizes the metric sums. Throws std::invalid_argument.
  explicit FilterTick(const FilterTickParams& params);

  /// Start of a trial from x0 (θ is wrapped). `control` decides every period (its controller is
  /// reset here); nullptr: no controller and no criterion, every input accepted.
  void BeginTrial(SharedControl* control, const State& x0);

  /// One period of a trial. Returns nullptr for an empty batch (no tick ran: nothing to decide).
  template <DeviceTick Tick>
  const PeriodResult* Step(std::span<const Tick> batch);

  /// Between trials the pendulum rests at `resting` over the (re-homing) cart: the state shown.
  template <DeviceTick Tick>
  static State Rest(const State& resting, std::span<const Tick> batch);

  const State& state() const { return x_; }
  const TrialMetricsAccumulator& metrics() const { return metrics_; }
  const PeriodResult& last() const { return result_; }

 private:
  const PeriodResult& Decide(std::uint32_t ticks, double u_user, double force_x_n);

  FilterTickParams params_;
  SharedControl* control_ = nullptr;
  TrialMetricsAccumulator metrics_;
  State x_ = State::Zero();
  std::int64_t period_ = 0;
  PeriodResult result_;
};

template <DeviceTick Tick>
const PeriodResult* FilterTick::Step(std::span<const Tick> batch) {
  if (batch.empty()) return nullptr;
  for (const Tick& tick : batch) {
    // The cart's own columns do not feed back into θ̈, so integrating the whole state with the
    // tick's acceleration and then overwriting the cart part is exact for the pendulum.
    x_ = Rk4Step(params_.model, x_, tick.cart_acc_mps2, params_.device_tick_s);
    x_[kCartPos] = tick.cart_pos_m;
    x_[kCartVel] = tick.cart_vel_mps;
  }
  const Tick& newest = batch.back();
  return &Decide(static_cast<std::uint32_t>(batch.size()), newest.u_user_mps2, newest.force_n[0]);
}

template <DeviceTick Tick>
State FilterTick::Rest(const State& resting, std::span<const Tick> batch) {
  State x = resting;
  if (!batch.empty()) {
    x[kCartPos] = batch.back().cart_pos_m;
    x[kCartVel] = batch.back().cart_vel_mps;
  }
  return x;
}

}  // namespace hsc::core
