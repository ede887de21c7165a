#include "hsc/device/device_loop.hpp"

#include <cmath>
#include <cstring>
#include <exception>

#include "hsc/device/detail/fixed_text.hpp"
#include "hsc/device/participant_spec.hpp"

// The loop's host side (ARCHITECTURE §4): construction, the posts of commands, controls and task
// states, collecting samples and status, and the ways to run it (lockstep, service, free-running
// real time). The tick is device_loop_tick.cpp; the inputs it takes device_loop_controls.cpp; its
// faults device_loop_safety.cpp; what it publishes device_loop_status.cpp.

namespace hsc::device {

using detail::CopyText;

namespace {

constexpr int kResyncPeriods = 10;
// Real time: how many watchdog leases of the loop's own clock a stall may add to the lease's
// device time before the arm is held anyway (device_loop_safety.cpp).
constexpr int kStallBoundLeases = 2;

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
      stall_bound_lease_(kStallBoundLeases * SecondsToNs(config.watchdog_lease_s)),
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

ParticipantContext DeviceLoop::MakeParticipantContext() {
  ParticipantContext context = ParticipantContextFor(config_);
  context.handle_input = &handle_input_;
  return context;
}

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
        participants_->ReplaceParticipant(MakeParticipant(spec, MakeParticipantContext()));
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
    Step(next_deadline_ns_, i + 1 == n);
  }
}

}  // namespace hsc::device
