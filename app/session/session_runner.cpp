#include "hsc/app/session/session_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <utility>

#include "hsc/app/session/detail/session_runner_parts.hpp"

namespace hsc::app {

using detail::Clock;
using detail::CopyText;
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

bool SessionRunner::Post(OperatorIntent intent) {
  return requests_.TryPush(intent);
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
  HandleEvents(machine_.Handle(options_.scripted ? OperatorIntent::kQuit : OperatorIntent::kPause,
                               session_time_s_));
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
  if (options_.scripted) machine_.Handle(OperatorIntent::kStartOrContinue, session_time_s_);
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
        HandleEvents(machine_.Handle(OperatorIntent::kQuit, session_time_s_));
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

void SessionRunner::Fault(const std::string& reason) {
  result_.faults.push_back(reason);
  SetMessage(reason);
  HandleEvents(machine_.OnFault(reason, session_time_s_));
}

void SessionRunner::HandleEvents(const RunnerEvents& events) {
  if (events.trial_aborted) EndTrial(core::TrialStatus::kAborted, events.abort_reason);
  if (events.trial_completed) EndTrial(core::TrialStatus::kComplete, "");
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

void SessionRunner::EndTrial(core::TrialStatus status, const std::string& reason) {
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
  if (status == core::TrialStatus::kComplete) {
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
  HandleEvents(machine_.Handle(OperatorIntent::kResetDevice, session_time_s_));
  if (options_.scripted)
    HandleEvents(machine_.Handle(OperatorIntent::kStartOrContinue, session_time_s_));
}

void SessionRunner::DrainRequests() {
  OperatorIntent intent;
  while (requests_.TryPop(&intent)) {
    switch (intent) {
      case OperatorIntent::kStartOrContinue:
      case OperatorIntent::kPause:
      case OperatorIntent::kAbortTrial:
      case OperatorIntent::kQuit:
        HandleEvents(machine_.Handle(intent, session_time_s_));
        break;
      case OperatorIntent::kEmergencyStop: {
        device::DeviceControl control;
        control.kind = device::ControlKind::kEStop;
        link_.SendControl(control, options_.control_timeout);
        break;
      }
      case OperatorIntent::kResetDevice:
        if (machine_.state() == RunnerState::kFaulted) HandleReset();
        break;
      case OperatorIntent::kConfirmEnable:
        if (machine_.state() == RunnerState::kFaulted && needs_setup_ && !device_lost_) {
          options_.confirm_enable = true;
          HandleReset();
          options_.confirm_enable = false;
        }
        break;
      case OperatorIntent::kConfirmSetupStep:  // only during the set-up walk-through
      case OperatorIntent::kNone:
      case OperatorIntent::kAddNote:  // the display loop's: it writes the note
        break;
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
