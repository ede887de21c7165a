// One period's exchange with the device (ARCHITECTURE §4): the lockstep step, the real-time
// take and send, and the timing of each decision to the tick it reaches the handle.

#include "hsc/app/session/session_runner.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "hsc/app/session/detail/session_runner_parts.hpp"

namespace hsc::app {

using detail::Clock;
using detail::ToSeconds;

device::FilterCommand SessionRunner::PeriodCommand() {
  device::FilterCommand command;
  command.seq = ++seq_;
  command.mode = machine_.filter_mode();
  command.trial_id = machine_.state() == RunnerState::kTrial ? trial_->begin.trial_id : 0;
  command.action = next_action_;
  command.u_applied_mps2 = next_u_applied_;
  return command;
}

bool SessionRunner::ExchangeLockstep() {
  if (device_lost_) return false;
  device::FilterCommand command = PeriodCommand();
  // In a trial the periods are counted from its start, so its device ticks fall into the same
  // filter periods whatever ran before it (a replayed trial meets every decision on its tick).
  const std::uint32_t ticks = core::DeviceTicksInPeriod(
      machine_.state() == RunnerState::kTrial ? tick_.metrics().samples() : period_,
      plan_.metrics.sample_period_s, options_.device_tick_s);
  // Storage back-pressure: while the writer's queues could not take this period's samples, the
  // device is stepped by no ticks (which keeps its lockstep lease fed) and nothing advances, so
  // the simulation waits for the disk instead of dropping samples or starving the device.
  const bool hold = machine_.state() == RunnerState::kTrial && !sink_.HasRoom(ticks);
  command.ticks_to_advance = hold ? 0 : ticks;
  command.task_state = displayed_;
  const Clock::time_point asked = Clock::now();
  NoteCommandSent(command.seq);
  const device::LinkResult result = link_.Step(command, &batch_, options_.step_timeout);
  if (result != device::LinkResult::kOk) {
    batch_.count = 0;
    if (machine_.state() == RunnerState::kTrial) ++trial_->timing.step_timeouts;
    if (result == device::LinkResult::kTimeout || result == device::LinkResult::kDeviceLost) {
      device_lost_ = true;
      lost_since_ = Clock::now();
      // One fault per loss: a device that answers liveliness but keeps missing steps is the
      // same loss until a step succeeds again. The time is how long this step waited.
      if (!step_loss_reported_) {
        step_loss_reported_ = true;
        const auto waited =
            std::chrono::duration_cast<std::chrono::milliseconds>(lost_since_ - asked).count();
        Fault(std::string("device lost: lockstep step ") + device::Describe(result) + " after " +
              std::to_string(waited) + " ms");
      }
    }
    return false;
  }
  step_loss_reported_ = false;
  if (options_.lockstep_speed > 0.0) {
    // Paced: each period takes its share of wall time; a period that ran late is not made up.
    const auto share = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(plan_.metrics.sample_period_s / options_.lockstep_speed));
    const Clock::time_point now = Clock::now();
    next_deadline_ = std::max(next_deadline_ + share, now);
    std::this_thread::sleep_until(next_deadline_);
  }
  if (hold) {
    batch_.count = 0;
    if (!storage_hold_) {
      storage_hold_ = true;
      SetMessage(
          "storage: the database is behind; the simulated trial waits for it (nothing "
          "is dropped)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return false;
  }
  if (storage_hold_) {
    storage_hold_ = false;
    SetMessage("storage: caught up; the trial goes on");
  }
  ++period_;
  device_ticks_total_ += command.ticks_to_advance;
  session_time_s_ = static_cast<double>(device_ticks_total_) * options_.device_tick_s;
  return true;
}

bool SessionRunner::ExchangeRealTime() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(plan_.metrics.sample_period_s));
  next_deadline_ += period;
  std::this_thread::sleep_until(next_deadline_);
  const Clock::time_point now = Clock::now();
  const double late_s = ToSeconds(now - next_deadline_);
  loop_error_max_s_ = std::max(loop_error_max_s_, late_s);
  if (late_s >= plan_.metrics.sample_period_s) {
    const auto missed = static_cast<std::int64_t>(late_s / plan_.metrics.sample_period_s);
    missed_total_ += missed;
    if (machine_.state() == RunnerState::kTrial) trial_->timing.missed_ticks += missed;
    // Keep the period grid; do not run the missed ticks back to back.
    next_deadline_ += period * missed;
  }
  ++period_;
  session_time_s_ = ToSeconds(now - start_wall_);
  if (device_lost_) return false;
  batch_.count = link_.TakeSamples(&batch_);
  return true;
}

void SessionRunner::SendRealTimeCommand() {
  const device::FilterCommand command = PeriodCommand();
  link_.SendCommand(command);
  NoteCommandSent(command.seq);
}

void SessionRunner::NoteCommandSent(std::uint64_t seq) {
  if (!decided_) return;
  decided_ = false;
  timed_seq_ = seq;
  timed_judged_at_s_ = decided_at_s_;
}

void SessionRunner::TimeDecisions(std::span<const device::DeviceSample> samples) {
  if (timed_seq_ == 0) return;
  for (const device::DeviceSample& sample : samples) {
    if (sample.command_seq < timed_seq_) continue;
    const double latency = sample.time_s - timed_judged_at_s_;
    decision_latencies_s_[static_cast<std::size_t>(result_.decisions_timed) %
                          decision_latencies_s_.size()] = latency;
    ++result_.decisions_timed;
    result_.decision_latency_max_s = std::max(result_.decision_latency_max_s, latency);
    timed_seq_ = 0;
    return;
  }
}

}  // namespace hsc::app
