#pragma once

// The session runner (ARCHITECTURE §4 per-tick flow, §8): owns the filter loop at t_s on the thread
// that calls Run(). Every period, whatever the runner state (idle, trial, re-home), it sends a
// FilterCommand so the device's watchdog stays fed:
//   device sample batch → core::FilterTick (θ integrated over it, u_user, criterion + shadow,
//   metric counts) → FilterCommand → TaskState to the displays and the participant model →
//   samples to the sink.
// It never waits on a display or a disk: the console and display threads read the newest
// RunnerSnapshot, and no call of the sink waits for the disk (the storage writer's thread writes
// the trial rows and computes the metrics from the samples handed over at a trial's end).
// The operator's intents (ui/operator_intent.hpp) arrive through a single-producer queue (Post,
// from the console thread).

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hsc/app/session/session_plan.hpp"
#include "hsc/app/session/session_setup.hpp"
#include "hsc/app/session/session_state_machine.hpp"
#include "hsc/app/session/trial_sink.hpp"
#include "hsc/base/spsc_ring.hpp"
#include "hsc/base/triple_buffer.hpp"
#include "hsc/device/device_link.hpp"
#include "hsc/device/real_time.hpp"

namespace hsc::app {

struct RunnerOptions {
  DeviceSetup setup;
  double device_tick_s = 1e-3;
  std::chrono::milliseconds connect_timeout{10000};
  std::chrono::milliseconds control_timeout{3000};
  std::chrono::milliseconds step_timeout{2000};
  /// Real time: the filter thread asks for SCHED_FIFO at this priority (0: it is left as it
  /// is); granted or not, the session's setup JSON records it (`filter_thread`).
  int filter_thread_priority = device::kFilterThreadPriority;
  /// Start, continue after set breaks and reset faults without a person (demo, simulate,
  /// tests). A restarted device is still re-enabled only with confirm_enable.
  bool scripted = false;
  /// Re-enable a restarted device without waiting for OperatorIntent::kConfirmEnable
  /// (`--confirm-enable`).
  bool confirm_enable = false;
  /// Give up waiting for a lost device after this long (0: wait for the operator).
  std::chrono::milliseconds lost_device_give_up{0};
  /// Lockstep: at most this many times real time (the thread sleeps to each period's share of
  /// wall time), so a person can follow a simulated session; 0: as fast as it runs.
  double lockstep_speed = 0.0;
  /// Called on the runner's thread once every set-up step has been confirmed and acknowledged
  /// by the device, before the device is enabled and before any trial: the place to store the
  /// session with its setup. When it throws, the device stays disabled and Run() throws.
  std::function<void(const SetupReport&)> on_setup;
  /// Called on the runner's thread when the session's set-up has been applied again to a
  /// restarted device (a new incarnation, after the operator confirmed re-enabling it), before
  /// it is enabled: the place to audit it. The report holds the new incarnation's id, zero
  /// offset and acknowledged values; `previous_incarnation` the one that was lost. When it
  /// throws, the device stays disabled and Run() throws.
  std::function<void(const SetupReport&, std::uint64_t previous_incarnation)> on_setup_reapplied;
};

/// What the console and the participant display draw; published every tick.
struct RunnerSnapshot {
  RunnerState state = RunnerState::kReady;
  bool waiting_for_operator = true;
  int plan_index = 0;
  int plan_size = 0;
  int set_index = 0;
  int set_count = 0;
  int trial_in_set = 0;
  int trials_in_set = 0;
  int attempt = 1;
  double remaining_s = 0.0;
  double session_time_s = 0.0;
  double trial_time_s = 0.0;  ///< As displayed.
  std::array<double, 4> x{};  ///< [θ, θ̇, x_c, ẋ_c] as displayed.
  int live_actions = 0;
  int live_rejected = 0;
  bool criterion_active = false;
  bool in_region = false;
  bool success = false;
  double balance_time_s = 0.0;
  device::DeviceMode device_mode = device::DeviceMode::kDisabled;
  std::uint32_t device_faults = 0;
  std::array<char, 160> message{};  ///< The latest fault or refusal, for the operator.
  /// Counts the messages set: a message repeated word for word is still a new one.
  std::uint32_t message_count = 0;
  /// The set-up walk-through: the step now running or awaiting the operator (0 ..
  /// kSetupStepCount − 1; kSetupStepCount once done), whether it waits for a key, and its prompt.
  int setup_step = 0;
  bool setup_waiting = false;
  std::array<char, 160> setup_prompt{};
  double loop_period_error_p99_s = 0.0;
  double device_period_error_p99_s = 0.0;
  std::int64_t missed_ticks = 0;
  bool lockstep = false;
};

struct SessionResult {
  RunnerState final_state = RunnerState::kReady;  ///< kDone or kQuit.
  int trials_completed = 0;
  int trials_aborted = 0;
  std::int64_t filter_ticks = 0;
  std::int64_t missed_ticks = 0;
  std::int64_t samples_dropped = 0;
  std::vector<std::string> faults;  ///< Every fault the session met, in order.
  /// When a trial period's decision reached the handle: device time from the newest sample the
  /// filter judged to the first device tick under the command that carried the decision
  /// (DeviceSample::command_seq). Over the session's trial periods (the last
  /// kDecisionLatencyWindow of them for the 99th percentile); 0 when none was seen.
  std::int64_t decisions_timed = 0;
  double decision_latency_p50_s = 0.0;
  double decision_latency_p99_s = 0.0;
  double decision_latency_max_s = 0.0;
};

class SessionRunner {
 public:
  /// Builds the shared controls of every set (solves the LQRs, sizes every buffer).
  /// @throws std::invalid_argument on a bad plan or parameters.
  SessionRunner(SessionPlan plan, device::DeviceLink& link, TrialSink& sink, RunnerOptions options);
  ~SessionRunner();
  SessionRunner(const SessionRunner&) = delete;
  SessionRunner& operator=(const SessionRunner&) = delete;

  /// Connects, walks through the set-up (SetupStep order: each step waits for
  /// OperatorIntent::kConfirmSetupStep unless scripted, then its controls must be acknowledged by
  /// the device), reports it (options.on_setup), enables the device, runs the session to done or
  /// quit, then disables the device. @throws std::runtime_error when no device answers, it refuses
  /// a set-up control, or the operator quits during the set-up: always before any trial started.
  SessionResult Run();

  /// What the walk-through did and what the device acknowledged (complete once on_setup ran).
  const SetupReport& setup_report() const { return setup_report_; }

  /// Any one thread (the console). False when the queue is full. Start / continue, pause, abort
  /// trial and quit go to the state machine; e-stop, reset device and confirm enable to the
  /// device; confirm set-up step to the walk-through (ignored after it); none and add note are
  /// nothing for the runner (the display loop writes notes) and are ignored.
  bool Post(OperatorIntent intent);

  /// Any one thread (the display loop, which reads the participant's input device): the input
  /// device is gone (`reason`, e.g. "gamepad 'X' was disconnected"). The runner takes it as a
  /// fault at its next period: a running trial is aborted with the reason, the device holds the
  /// arm, and the operator resets (the input back) or quits (the session stays resumable).
  /// Never blocks.
  void ReportInputLost(const std::string& reason);

  /// The newest snapshot; false before the first. One reader thread (the display loop).
  bool ReadSnapshot(RunnerSnapshot* out) const { return snapshot_.ReadNewest(out); }

 private:
  struct ActiveTrial;
  void SetUpDevice(bool enable, bool walk_through);
  SetupStepRecord BeginStep(SetupStep step, bool walk_through);
  void EndStep(SetupReport* report, SetupStepRecord record, const device::DeviceStatus& status);
  void WaitForZeroing(std::uint64_t zero_count_before);
  std::uint64_t SendControlOrThrow(const device::DeviceControl& control, const char* what);
  /// This period's FilterCommand, in lockstep and in real time: the next sequence number, the
  /// state's filter mode, the running trial's id (0 outside trials) and the latest decision.
  /// Real-time safe: no allocation, lock or log.
  device::FilterCommand PeriodCommand();
  bool ExchangeLockstep();
  bool ExchangeRealTime();
  void SendRealTimeCommand();
  void ProcessBatch();
  void CheckDeviceHealth();
  void HandleEvents(const RunnerEvents& events);
  void BeginTrial(const RunnerEvents& events);
  void EndTrial(core::TrialStatus status, const std::string& reason);
  void DrainRequests();
  void HandleReset();
  void Fault(const std::string& reason);
  void Publish();
  void SetMessage(const std::string& text);
  void SetMessage(const std::array<char, 160>& text);
  void CheckStorageBeforeTrial();
  std::shared_ptr<TrialSamples> MakeSampleBuffer() const;

  /// Sample buffers made up front: the trial running, the one whose metrics are being computed,
  /// and one to spare.
  static constexpr int kSampleBuffers = 3;

  SessionPlan plan_;
  device::DeviceLink& link_;
  TrialSink& sink_;
  RunnerOptions options_;
  std::vector<std::unique_ptr<core::SharedControl>> controls_;
  std::vector<int> trials_in_set_;  ///< Planned trials per set index (from the plan, once).
  SessionStateMachine machine_;
  core::FilterTick tick_;
  base::SpscRing<OperatorIntent> requests_{64};
  base::TripleBuffer<std::array<char, 160>> input_lost_;  ///< display loop → filter thread
  // Mutable: ReadSnapshot takes the newest value (the display loop is its one reader).
  mutable base::TripleBuffer<RunnerSnapshot> snapshot_;
  RunnerSnapshot shown_;
  SessionResult result_;
  SetupReport setup_report_;

  // Loop state.
  std::int64_t period_ = 0;
  std::int64_t device_ticks_total_ = 0;
  double session_time_s_ = 0.0;
  std::uint64_t seq_ = 0;
  std::uint64_t next_trial_id_ = 1;
  /// The latest decision, for the next FilterCommand.
  core::FilterAction next_action_ = core::FilterAction::kAccept;
  double next_u_applied_ = 0.0;
  /// Timing of the decisions (SessionResult::decision_latency_*): the device time of the
  /// newest sample the latest trial decision judged, and the command that carries it.
  bool decided_ = false;
  double decided_at_s_ = 0.0;
  std::uint64_t timed_seq_ = 0;
  double timed_judged_at_s_ = 0.0;
  static constexpr std::size_t kDecisionLatencyWindow = 1 << 16;
  std::vector<double> decision_latencies_s_;  ///< A ring, sized at construction.
  void NoteCommandSent(std::uint64_t seq);
  void TimeDecisions(std::span<const device::DeviceSample> samples);
  device::DeviceSampleBatch batch_;
  core::State x_ = core::State::Zero();
  core::TaskState displayed_;
  std::uint64_t incarnation_ = 0;
  bool device_lost_ = false;
  bool step_loss_reported_ = false;
  bool storage_hold_ = false;  ///< Lockstep: the device is held until storage has room.
  bool needs_setup_ = false;
  bool faulted_device_ = false;
  std::chrono::steady_clock::time_point lost_since_;
  std::chrono::steady_clock::time_point start_wall_;
  std::chrono::steady_clock::time_point next_deadline_;
  double loop_error_max_s_ = 0.0;
  std::int64_t missed_total_ = 0;
  std::unique_ptr<ActiveTrial> trial_;
  std::vector<std::shared_ptr<TrialSamples>> sample_buffers_;
};

}  // namespace hsc::app
