#include "hsc/app/session/session_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <utility>

#include "hsc/base/utc_time.hpp"

namespace hsc::app {
namespace {

using Clock = std::chrono::steady_clock;

void CopyText(std::array<char, 160>* out, const std::string& text) {
  out->fill('\0');
  std::memcpy(out->data(), text.data(), std::min(text.size(), out->size() - 1));
}

std::string Text(const std::array<char, 160>& text) {
  return std::string(text.data(), strnlen(text.data(), text.size()));
}

double ToSeconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

struct SessionRunner::ActiveTrial {
  TrialBegin begin;
  core::SharedControl* control = nullptr;
  double start_time_s = 0.0;
  std::shared_ptr<TrialSamples> samples;  // one of sample_buffers_, handed to the sink at the end
  TrialTiming timing;
  std::int64_t missed_at_start = 0;
};

SessionRunner::SessionRunner(SessionPlan plan, device::DeviceLink& link, TrialSink& sink,
                             RunnerOptions options)
    : plan_(std::move(plan)),
      link_(link),
      sink_(sink),
      options_(std::move(options)),
      machine_(
          [this] {
            std::vector<PlannedTrial> positions;
            positions.reserve(plan_.trials.size());
            for (const TrialPlan& trial : plan_.trials) positions.push_back(trial.position);
            return positions;
          }(),
          [this] {
            RunnerTimings timings = plan_.timings;
            if (options_.scripted) timings.auto_continue = true;
            return timings;
          }(),
          plan_.first_index, plan_.first_attempt),
      tick_([this] {
        core::FilterTickParams params;
        if (!plan_.set_controls.empty()) params.model = plan_.set_controls.front().controller.model;
        params.device_tick_s = options_.device_tick_s;
        params.metrics = plan_.metrics;
        return params;
      }()) {
  if (plan_.set_controls.empty()) {
    throw std::invalid_argument("session plan: no shared-control parameters for its sets");
  }
  for (const TrialPlan& trial : plan_.trials) {
    if (trial.control_index < 0 ||
        trial.control_index >= static_cast<int>(plan_.set_controls.size())) {
      throw std::invalid_argument("session plan: a trial names set control " +
                                  std::to_string(trial.control_index) + " of " +
                                  std::to_string(plan_.set_controls.size()));
    }
    if (trial.position.set_index < 0) {
      throw std::invalid_argument("session plan: a trial has set index " +
                                  std::to_string(trial.position.set_index) + ", expected >= 0");
    }
  }
  if (!(options_.device_tick_s > 0.0)) {
    throw std::invalid_argument("runner: the device tick must be > 0 s");
  }
  core::Validate(plan_.metrics);
  for (const core::SharedControlParams& params : plan_.set_controls) {
    controls_.push_back(std::make_unique<core::SharedControl>(params));
  }
  trial_ = std::make_unique<ActiveTrial>();
  for (int i = 0; i < kSampleBuffers; ++i) sample_buffers_.push_back(MakeSampleBuffer());
  decision_latencies_s_.assign(kDecisionLatencyWindow, 0.0);
  trial_->samples = sample_buffers_.front();
  displayed_.x = plan_.initial_state;
  x_ = plan_.initial_state;
  shown_.plan_size = machine_.plan_size();
  int sets = 0;
  for (const TrialPlan& trial : plan_.trials) sets = std::max(sets, trial.position.set_index + 1);
  shown_.set_count = sets;
  trials_in_set_.assign(static_cast<std::size_t>(std::max(sets, 1)), 0);
  for (const TrialPlan& trial : plan_.trials) {
    ++trials_in_set_[static_cast<std::size_t>(trial.position.set_index)];
  }
}

SessionRunner::~SessionRunner() = default;

std::shared_ptr<TrialSamples> SessionRunner::MakeSampleBuffer() const {
  auto buffer = std::make_shared<TrialSamples>();
  const double period_s = plan_.metrics.sample_period_s;
  buffer->samples.reserve(static_cast<std::size_t>(plan_.timings.trial_s / period_s) + 16);
  buffer->params = plan_.metrics;
  return buffer;
}

bool SessionRunner::Post(OperatorRequest request) {
  return requests_.TryPush(request);
}

void SessionRunner::SetMessage(const std::string& text) {
  CopyText(&shown_.message, text);
  ++shown_.message_count;
}

void SessionRunner::SetMessage(const std::array<char, 160>& text) {
  shown_.message = text;
  shown_.message.back() = '\0';
  ++shown_.message_count;
}

void SessionRunner::CheckStorageBeforeTrial() {
  // A trial whose data could not be kept does not start (app/README.md, "Full disk"): the
  // operator frees space and starts again; a scripted session ends, resumable.
  if (machine_.state() != RunnerState::kCountdown) return;
  std::array<char, 160> why{};
  if (sink_.ReadyForTrial(&why)) return;
  const std::string reason(why.data());
  result_.faults.push_back(reason);
  SetMessage(reason);
  HandleEvents(machine_.Handle(options_.scripted ? OperatorCommand::kQuit : OperatorCommand::kPause,
                               session_time_s_));
}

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
    OperatorRequest request;
    while (shown_.setup_waiting && requests_.TryPop(&request)) {
      if (request == OperatorRequest::kConfirmSetupStep) {
        shown_.setup_waiting = false;
      } else if (request == OperatorRequest::kQuit) {
        throw std::runtime_error(std::string("set-up stopped by the operator at step '") +
                                 SetupStepName(step) + "' (no trial ran, nothing was stored)");
      } else if (request == OperatorRequest::kEStop) {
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
  // device only ticks when stepped: step it (disabled, idle) until then.
  const Clock::time_point give_up = Clock::now() + options_.control_timeout;
  while (true) {
    const device::DeviceStatus status = link_.Status();
    if (status.zero_count > zero_count_before && !status.zeroing) return;
    if (Clock::now() > give_up) {
      throw std::runtime_error(
          "device setup: zero the force sensor: the device did not report "
          "the zeroing done within " +
          std::to_string(options_.control_timeout.count()) + " ms");
    }
    if (link_.lockstep()) {
      device::FilterCommand command;
      command.seq = ++seq_;
      command.mode = device::FilterMode::kIdle;
      command.ticks_to_advance = 16;
      command.task_state = displayed_;
      const device::LinkResult result = link_.Step(command, &batch_, options_.step_timeout);
      if (result != device::LinkResult::kOk && result != device::LinkResult::kTimeout) {
        throw std::runtime_error(
            std::string("device setup: zero the force sensor: lockstep step ") +
            device::Describe(result));
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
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

  // The shoulder first: the limits are then checked against the workspace it implies.
  step = BeginStep(SetupStep::kWorkspace, walk_through);
  control = {};
  control.kind = device::ControlKind::kSetShoulder;
  control.shoulder_m = setup.shoulder_m;
  step.command_ids.push_back(SendControlOrThrow(control, "set shoulder position"));
  control = {};
  control.kind = device::ControlKind::kSetLimits;
  control.limits = setup.limits;
  step.command_ids.push_back(SendControlOrThrow(control, "set workspace limits"));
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

SessionResult SessionRunner::Run() {
  if (link_.WaitForDevice(options_.connect_timeout) != device::LinkResult::kOk) {
    throw std::runtime_error("no device answered within " +
                             std::to_string(options_.connect_timeout.count()) +
                             " ms (is nact3d-device running on this DDS domain?)");
  }
  shown_.lockstep = link_.lockstep();
  if (link_.lockstep()) {
    setup_report_.filter_thread = "lockstep";
  } else if (options_.filter_thread_priority > 0) {
    // The real-time path: a CPU-heavy program beside the station must not hold this thread
    // back past the device's 100-ms watchdog (app/README.md, "Faults").
    const device::RealTimeGrant grant = device::TrySchedFifo(options_.filter_thread_priority);
    setup_report_.filter_thread =
        grant.sched_fifo_granted
            ? "SCHED_FIFO " + std::to_string(grant.sched_priority)
            : "SCHED_OTHER (SCHED_FIFO refused: " + grant.sched_fifo_error + ")";
  }
  SetUpDevice(true, true);
  if (options_.scripted) machine_.Handle(OperatorCommand::kStart, session_time_s_);
  start_wall_ = Clock::now();
  next_deadline_ = start_wall_;
  while (!machine_.finished()) {
    const bool exchanged = link_.lockstep() ? ExchangeLockstep() : ExchangeRealTime();
    if (exchanged) {
      ProcessBatch();
      // Real time: the decision goes out in the period it was made (ARCHITECTURE §4). In
      // lockstep it travels with the next step, which is when the device runs on.
      if (!link_.lockstep()) SendRealTimeCommand();
    }
    CheckDeviceHealth();
    CheckStorageBeforeTrial();
    if (!device_lost_) {
      HandleEvents(machine_.Advance(
          session_time_s_, batch_.count > 0 && batch_.samples[batch_.count - 1].rehome_done));
    }
    DrainRequests();
    if (options_.scripted && machine_.state() == RunnerState::kFaulted) HandleReset();
    std::array<char, 160> problem{};
    if (sink_.TakeProblem(&problem)) SetMessage(problem);
    Publish();
    if (device_lost_) {
      // Nothing to exchange with: poll for the device's return without spinning.
      if (options_.lost_device_give_up.count() > 0 &&
          Clock::now() - lost_since_ > options_.lost_device_give_up) {
        HandleEvents(machine_.Handle(OperatorCommand::kQuit, session_time_s_));
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  if (!device_lost_) {
    device::DeviceControl disable;
    disable.kind = device::ControlKind::kDisable;
    link_.SendControl(disable, options_.control_timeout);
  }
  result_.final_state = machine_.state();
  result_.missed_ticks = missed_total_;
  if (result_.decisions_timed > 0) {
    std::vector<double> latencies(
        decision_latencies_s_.begin(),
        decision_latencies_s_.begin() +
            static_cast<std::ptrdiff_t>(std::min<std::size_t>(
                static_cast<std::size_t>(result_.decisions_timed), decision_latencies_s_.size())));
    std::sort(latencies.begin(), latencies.end());
    const auto nearest_rank = [&](std::size_t percent) {
      return latencies[(latencies.size() * percent + 99) / 100 - 1];
    };
    result_.decision_latency_p50_s = nearest_rank(50);
    result_.decision_latency_p99_s = nearest_rank(99);
  }
  Publish();
  return result_;
}

bool SessionRunner::ExchangeLockstep() {
  if (device_lost_) return false;
  device::FilterCommand command;
  command.seq = ++seq_;
  command.mode = machine_.filter_mode();
  command.trial_id = machine_.state() == RunnerState::kTrial ? trial_->begin.trial_id : 0;
  command.action = next_action_;
  command.u_applied_mps2 = next_u_applied_;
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
  device::FilterCommand command;
  command.seq = ++seq_;
  command.mode = machine_.filter_mode();
  command.trial_id = machine_.state() == RunnerState::kTrial ? trial_->begin.trial_id : 0;
  command.action = next_action_;
  command.u_applied_mps2 = next_u_applied_;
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

void SessionRunner::CheckDeviceHealth() {
  const device::LinkHealth health = link_.Health();
  if (!device_lost_ && !health.connected) {
    device_lost_ = true;
    lost_since_ = Clock::now();
    Fault("device lost: its liveliness lapsed (process stopped or unreachable)");
    return;
  }
  if (device_lost_ && health.connected && health.incarnation_id != 0) {
    device_lost_ = false;
    if (health.incarnation_id != incarnation_) {
      needs_setup_ = true;
      SetMessage("the device restarted (new incarnation) and is disabled: confirm to enable it");
    }
    return;
  }
  if (device_lost_) return;
  if (health.incarnation_id != 0 && health.incarnation_id != incarnation_) {
    needs_setup_ = true;
    Fault("the device restarted (new incarnation id); it is disabled until confirmed");
    return;
  }
  const device::DeviceStatus status = link_.Status();
  shown_.device_period_error_p99_s = status.period_error_p99_s;
  if (!faulted_device_ && status.mode == device::DeviceMode::kSafeHold) {
    faulted_device_ = true;
    const std::string reason = Text(status.fault_reason);
    Fault("device safe hold: " + (reason.empty() ? std::string("fault latched") : reason));
  }
}

void SessionRunner::Fault(const std::string& reason) {
  result_.faults.push_back(reason);
  SetMessage(reason);
  HandleEvents(machine_.OnFault(reason, session_time_s_));
}

void SessionRunner::HandleEvents(const RunnerEvents& events) {
  if (events.trial_aborted) EndTrial(TrialStatus::kAborted, events.abort_reason);
  if (events.trial_completed) EndTrial(TrialStatus::kComplete, "");
  if (events.trial_started) BeginTrial(events);
  if (events.refused) SetMessage(events.refusal);
}

void SessionRunner::BeginTrial(const RunnerEvents& events) {
  const TrialPlan& planned = plan_.trials[static_cast<std::size_t>(events.plan_index)];
  ActiveTrial& trial = *trial_;
  trial.control = controls_[static_cast<std::size_t>(planned.control_index)].get();
  trial.begin = {};
  trial.begin.plan_index = events.plan_index;
  trial.begin.set_index = planned.position.set_index;
  trial.begin.trial_in_set = planned.position.trial_in_set;
  trial.begin.attempt = events.attempt;
  trial.begin.assistance = planned.assistance;
  trial.begin.control_index = planned.control_index;
  trial.begin.control = &trial.control->params();
  trial.begin.metrics = &plan_.metrics;
  trial.begin.trial_id = next_trial_id_++;
  trial.start_time_s = session_time_s_;
  // A buffer the sink is done with. All still in use means a sink whose metrics have waited
  // for whole trials (a writer stalled on its disk): then, and only then, one more is made.
  trial.samples = nullptr;
  for (const std::shared_ptr<TrialSamples>& buffer : sample_buffers_) {
    if (!buffer->in_use.load(std::memory_order_acquire)) {
      trial.samples = buffer;
      break;
    }
  }
  if (!trial.samples) {
    sample_buffers_.push_back(MakeSampleBuffer());
    trial.samples = sample_buffers_.back();
  }
  trial.samples->samples.clear();
  trial.samples->in_use.store(true, std::memory_order_relaxed);
  trial.timing = {};
  core::State x0 = plan_.initial_state;
  x0[core::kCartPos] = x_[core::kCartPos];
  x0[core::kCartVel] = x_[core::kCartVel];
  tick_.BeginTrial(trial.control, x0);
  x_ = x0;
  displayed_.x = x0;
  displayed_.trial_time_s = 0.0;
  next_action_ = core::FilterAction::kAccept;
  next_u_applied_ = 0.0;
  sink_.BeginTrial(trial.begin);
}

void SessionRunner::EndTrial(TrialStatus status, const std::string& reason) {
  ActiveTrial& trial = *trial_;
  TrialEnd end;
  end.status = status;
  end.reason = reason;
  end.timing = trial.timing;
  end.timing.max_period_error_s = loop_error_max_s_;
  // Handed over: the sink computes the metrics off this thread and then releases the buffer.
  end.samples = trial.samples;
  sink_.EndTrial(end);
  result_.samples_dropped += trial.timing.samples_dropped;
  if (status == TrialStatus::kComplete) {
    ++result_.trials_completed;
  } else {
    ++result_.trials_aborted;
  }
  loop_error_max_s_ = 0.0;
}

void SessionRunner::HandleReset() {
  if (device_lost_) return;
  if (needs_setup_) {
    if (!options_.confirm_enable) return;  // waits for kConfirmEnable
    // The session's set-up, confirmed before its first trial, applied again to the new
    // incarnation without a second walk-through (the re-enable itself was confirmed).
    try {
      SetUpDevice(true, false);
    } catch (const std::runtime_error& e) {
      if (link_.Health().connected) throw;  // refused by a live device: the session stops
      // Lost again while its set-up was re-applied: one more loss, waited out like the first.
      device_lost_ = true;
      lost_since_ = Clock::now();
      const std::string reason =
          std::string("device lost again while its set-up was re-applied (") + e.what() + ")";
      result_.faults.push_back(reason);
      SetMessage(reason);
      return;
    }
  } else {
    device::DeviceControl control;
    control.kind = device::ControlKind::kReset;
    const device::ControlAck reset = link_.SendControl(control, options_.control_timeout);
    control = {};
    control.kind = device::ControlKind::kEnable;
    const device::ControlAck enable = link_.SendControl(control, options_.control_timeout);
    if (reset.result != device::LinkResult::kOk || enable.result != device::LinkResult::kOk) {
      SetMessage(
          std::string("device reset failed: ") +
          device::Describe(reset.result != device::LinkResult::kOk ? reset.result : enable.result));
      return;
    }
    faulted_device_ = false;
  }
  HandleEvents(machine_.Handle(OperatorCommand::kReset, session_time_s_));
  if (options_.scripted) HandleEvents(machine_.Handle(OperatorCommand::kStart, session_time_s_));
}

void SessionRunner::DrainRequests() {
  OperatorRequest request;
  while (requests_.TryPop(&request)) {
    switch (request) {
      case OperatorRequest::kStart:
        HandleEvents(machine_.Handle(OperatorCommand::kStart, session_time_s_));
        break;
      case OperatorRequest::kPause:
        HandleEvents(machine_.Handle(OperatorCommand::kPause, session_time_s_));
        break;
      case OperatorRequest::kAbortTrial:
        HandleEvents(machine_.Handle(OperatorCommand::kAbortTrial, session_time_s_));
        break;
      case OperatorRequest::kEStop: {
        device::DeviceControl control;
        control.kind = device::ControlKind::kEStop;
        link_.SendControl(control, options_.control_timeout);
        break;
      }
      case OperatorRequest::kResetDevice:
        if (machine_.state() == RunnerState::kFaulted) HandleReset();
        break;
      case OperatorRequest::kConfirmEnable:
        if (machine_.state() == RunnerState::kFaulted && needs_setup_ && !device_lost_) {
          options_.confirm_enable = true;
          HandleReset();
          options_.confirm_enable = false;
        }
        break;
      case OperatorRequest::kQuit:
        HandleEvents(machine_.Handle(OperatorCommand::kQuit, session_time_s_));
        break;
      case OperatorRequest::kConfirmSetupStep:
        break;  // only during the set-up walk-through
    }
  }
}

void SessionRunner::Publish() {
  shown_.state = machine_.state();
  shown_.waiting_for_operator = machine_.waiting_for_operator();
  shown_.plan_index = machine_.plan_index();
  shown_.attempt = machine_.attempt();
  const PlannedTrial& position = machine_.current();
  shown_.set_index = position.set_index;
  shown_.trial_in_set = position.trial_in_set;
  shown_.trials_in_set = trials_in_set_[static_cast<std::size_t>(position.set_index)];
  shown_.remaining_s = machine_.remaining_s(session_time_s_);
  shown_.session_time_s = session_time_s_;
  shown_.trial_time_s = displayed_.trial_time_s;
  for (int i = 0; i < 4; ++i) shown_.x[static_cast<std::size_t>(i)] = displayed_.x[i];
  shown_.live_actions = tick_.metrics().actions();
  shown_.live_rejected = tick_.metrics().rejected_actions();
  shown_.criterion_active = trial_->control != nullptr &&
                            trial_->control->params().criterion.kind != core::CriterionKind::kNone;
  shown_.success = tick_.metrics().success();
  shown_.balance_time_s = tick_.metrics().balance_time_s();
  shown_.loop_period_error_p99_s = loop_error_max_s_;
  shown_.missed_ticks = missed_total_;
  snapshot_.Publish(shown_);
}

}  // namespace hsc::app
