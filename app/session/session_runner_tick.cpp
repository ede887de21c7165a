// The tick (ARCHITECTURE §4): the period's batch through core::FilterTick, its record to the
// sink, the next decision and what the displays show.

#include "hsc/app/session/session_runner.hpp"

#include <span>
#include <vector>

#include "hsc/app/session/detail/session_runner_parts.hpp"

namespace hsc::app {

void SessionRunner::ProcessBatch() {
  const std::span<const device::DeviceSample> samples(batch_.samples.data(), batch_.count);
  TimeDecisions(samples);
  const bool in_trial = machine_.state() == RunnerState::kTrial;
  if (!samples.empty()) {
    shown_.device_mode = samples.back().mode;
    shown_.device_faults = samples.back().faults;
  }
  if (!in_trial) {
    // Between trials the pendulum rests hanging down over the (re-homing) cart, and the device
    // ignores the decision.
    next_action_ = core::FilterAction::kAccept;
    next_u_applied_ = 0.0;
    if (!samples.empty()) x_ = core::FilterTick::Rest(plan_.initial_state, samples);
  } else if (const core::PeriodResult* period = tick_.Step(samples)) {
    ActiveTrial& trial = *trial_;
    decided_ = true;
    decided_at_s_ = samples.back().time_s;
    x_ = period->x;
    next_action_ = period->decision.action;
    next_u_applied_ = period->decision.u_applied;
    if (!sink_.Push(*period)) ++trial.timing.samples_dropped;
    if (!sink_.PushDeviceBatch(batch_)) ++trial.timing.samples_dropped;
    std::vector<core::MetricSample>& metric_samples = trial.samples->samples;
    if (metric_samples.size() < metric_samples.capacity()) {
      metric_samples.push_back(core::ToMetricSample(*period));
    }
    ++trial.timing.filter_ticks;
    trial.timing.device_ticks += batch_.count;
    shown_.in_region = period->metrics.in_region;
    displayed_.trial_time_s = period->t_s;
  }
  // A trial period without device ticks (lockstep held while storage is full, or no samples
  // arrived in time): nothing new was judged, so the last decision stands.
  displayed_.x = x_;
  ++result_.filter_ticks;
  if (!link_.lockstep()) link_.SendTaskState(displayed_);
}

}  // namespace hsc::app
