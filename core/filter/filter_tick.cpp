#include "hsc/core/filter/filter_tick.hpp"

#include <cmath>
#include <stdexcept>

namespace hsc::core {

std::uint32_t DeviceTicksInPeriod(std::int64_t period, double filter_period_s,
                                  double device_tick_s) {
  const double ratio = filter_period_s / device_tick_s;
  const auto ticks_before = [ratio](std::int64_t k) {
    return static_cast<std::int64_t>(std::floor(static_cast<double>(k) * ratio + 1e-9));
  };
  return static_cast<std::uint32_t>(ticks_before(period + 1) - ticks_before(period));
}

FilterTick::FilterTick(const FilterTickParams& params) : params_(params), metrics_(params.metrics) {
  Validate(params_.model);
  if (!(params_.device_tick_s > 0.0) || !std::isfinite(params_.device_tick_s)) {
    throw std::invalid_argument("filter tick: the device tick must be a finite time > 0 s");
  }
}

void FilterTick::BeginTrial(SharedControl* control, const State& x0) {
  control_ = control;
  if (control_ != nullptr) control_->Reset();
  metrics_.Reset();
  x_ = x0;
  x_[kTheta] = WrapAngle(x_[kTheta]);
  period_ = 0;
  result_ = {};
}

const PeriodResult& FilterTick::Decide(std::uint32_t ticks, double u_user, double force_x_n) {
  PeriodResult& r = result_;
  r.period = period_;
  r.t_s = static_cast<double>(period_ + 1) * params_.metrics.sample_period_s;
  r.x = x_;
  r.u_user = u_user;
  r.handle_force_n = force_x_n;
  r.device_ticks = ticks;
  if (control_ != nullptr) {
    r.decision = control_->Decide(x_, u_user);
    r.criterion_evaluated = control_->params().criterion.kind != CriterionKind::kNone;
  } else {
    r.decision = Decision{};
    r.decision.u_applied =
        ApplyHybridFilter(HybridFilterParams{}, params_.model.u_sat_mps2, true, u_user, 0.0);
    r.criterion_evaluated = false;
  }
  r.metrics = metrics_.Add(ToMetricSample(r));
  ++period_;
  return r;
}

MetricSample ToMetricSample(const PeriodResult& period) {
  MetricSample sample;
  sample.x = period.x;
  sample.u_user = period.u_user;
  sample.criterion_evaluated = period.criterion_evaluated;
  sample.accepted = period.decision.accepted;
  sample.shadow_evaluated = period.decision.shadow_evaluated;
  sample.shadow_accepted = period.decision.shadow_accepted;
  return sample;
}

}  // namespace hsc::core
