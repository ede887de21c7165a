#include "hsc/app/session/storage_sink.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string_view>
#include <thread>
#include <utility>

#include "hsc/app/session/trial_parameters.hpp"
#include "hsc/base/utc_time.hpp"

namespace hsc::app {

StorageTrialSink::StorageTrialSink(storage::TrialWriter& writer, std::int64_t session_id,
                                   const RunnerTimings& timings, const DeviceSetup& setup,
                                   std::string actor, bool device_samples, bool wait_when_full,
                                   StorageProblems* problems)
    : writer_(writer),
      session_id_(session_id),
      timings_(timings),
      setup_(setup),
      actor_(std::move(actor)),
      device_samples_(device_samples),
      wait_when_full_(wait_when_full),
      problems_(problems) {}

void StorageProblems::Publish(const std::string& message) {
  Problem problem;
  problem.count = ++published_;
  std::memcpy(problem.text.data(), message.data(),
              std::min(message.size(), problem.text.size() - 1));
  latest_.Publish(problem);
}

bool StorageProblems::Take(std::array<char, 160>* out) {
  Problem problem;
  if (!latest_.ReadNewest(&problem) || problem.count == taken_) return false;
  taken_ = problem.count;
  *out = problem.text;
  return true;
}

void StorageTrialSink::PrepareParameters(std::vector<core::SharedControlParams> set_controls,
                                         const core::MetricParams& metrics) {
  set_controls_ = std::move(set_controls);
  metrics_ = metrics;
  parameters_json_.clear();
}

void StorageTrialSink::SetSession(std::int64_t session_id, const DeviceSetup& setup) {
  session_id_ = session_id;
  setup_ = setup;
  parameters_json_.clear();
  for (const core::SharedControlParams& control : set_controls_) {
    parameters_json_.push_back(TrialParametersJson(control, metrics_, timings_, setup_));
  }
}

bool StorageTrialSink::TakeProblem(std::array<char, 160>* out) {
  return problems_ != nullptr && problems_->Take(out);
}

bool StorageTrialSink::ReadyForTrial(std::array<char, 160>* out) {
  if (writer_.disk_full()) {
    std::snprintf(out->data(), out->size(),
                  "storage: the database's disk is full (its last commit failed); free disk "
                  "space to go on");
    return false;
  }
  const std::int64_t free_bytes = writer_.free_bytes();
  if (free_bytes < 0 || free_bytes >= kMinFreeBytesForATrial) return true;
  std::snprintf(out->data(), out->size(),
                "storage: only %.1f MiB free for the database (a trial needs %lld MiB); free "
                "disk space to go on",
                static_cast<double>(free_bytes) / (1 << 20),
                static_cast<long long>(kMinFreeBytesForATrial >> 20));
  return false;
}

bool StorageTrialSink::HasRoom(std::uint32_t device_samples) {
  return writer_.HasRoom(1, device_samples_ ? device_samples : 0);
}

namespace {

// Retries a hand-off for up to 10 s of waiting when allowed; once otherwise.
template <typename Push>
bool HandOver(bool wait, Push&& push) {
  if (push()) return true;
  if (!wait) return false;
  for (int i = 0; i < 10000; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (push()) return true;
  }
  return false;
}

}  // namespace

void StorageTrialSink::BeginTrial(const TrialBegin& begin) {
  storage::TrialRecord trial;
  trial.session_id = session_id_;
  trial.set_number = begin.set_index + 1;
  trial.trial_number = begin.trial_in_set + 1;
  trial.attempt = begin.attempt;
  trial.assistance = begin.assistance;
  criterion_ = begin.control->criterion.kind != core::CriterionKind::kNone;
  shadow_ = begin.control->shadow.kind != core::CriterionKind::kNone;
  if (shadow_) trial.shadow_criterion = std::string(core::ToString(begin.control->shadow.kind));
  // Built before the first trial when prepared; otherwise here.
  const auto index = static_cast<std::size_t>(begin.control_index);
  trial.parameters_json =
      begin.control_index >= 0 && index < parameters_json_.size()
          ? parameters_json_[index]
          : TrialParametersJson(*begin.control, *begin.metrics, timings_, setup_);
  trial.started_at = base::NowUtc();
  trial_ = writer_.BeginTrial(trial);
  ++trials_begun_;
  device_t0_s_ = -1.0;
}

bool StorageTrialSink::Push(const TickRecord& r) {
  storage::SampleRecord s;
  s.t_s = r.t_s;
  s.theta_rad = r.x[core::kTheta];
  s.theta_dot_rad_s = r.x[core::kThetaDot];
  s.x_c_m = r.x[core::kCartPos];
  s.x_c_dot_m_s = r.x[core::kCartVel];
  s.u_user_m_s2 = r.u_user;
  if (r.decision.controller_evaluated) s.u_c_m_s2 = r.decision.u_c;
  s.u_applied_m_s2 = r.decision.u_applied;
  s.accepted = r.decision.accepted;
  if (criterion_) s.criterion_value = r.decision.criterion_value;
  if (shadow_) {
    s.shadow_accepted = r.decision.shadow_accepted;
    s.shadow_value = r.decision.shadow_value;
  }
  s.handle_force_n = r.handle_force_n;
  return HandOver(wait_when_full_, [&] { return writer_.PushSample(trial_, s); });
}

bool StorageTrialSink::PushDeviceBatch(const device::DeviceSampleBatch& batch) {
  if (!device_samples_) return true;
  bool all = true;
  for (std::uint32_t i = 0; i < batch.count; ++i) {
    // Stored as it came, its time counted from the trial's first device tick.
    core::DeviceSample s = batch.samples[i];
    if (device_t0_s_ < 0.0) device_t0_s_ = s.time_s;
    s.time_s -= device_t0_s_;
    all = HandOver(wait_when_full_, [&] { return writer_.PushDeviceSample(trial_, s); }) && all;
  }
  return all;
}

void StorageTrialSink::EndTrial(const TrialEnd& end) {
  // A runner ends a trial complete or aborted (TrialEnd); any other status is a programmer's
  // error, not an end to store.
  if (end.status != core::TrialStatus::kComplete && end.status != core::TrialStatus::kAborted) {
    const std::string_view status = core::ToString(end.status);
    std::fprintf(stderr,
                 "StorageTrialSink::EndTrial: a trial ended %.*s; expected complete or aborted\n",
                 static_cast<int>(status.size()), status.data());
    std::abort();
  }
  storage::TrialOutcome outcome;
  outcome.status = end.status;
  outcome.reason = end.reason;
  outcome.ended_at = base::NowUtc();
  outcome.actor = {actor_, end.reason};
  outcome.timing.ticks = static_cast<double>(end.timing.filter_ticks);
  outcome.timing.overruns = static_cast<double>(end.timing.missed_ticks);
  outcome.timing.tick_jitter_max_s = end.timing.max_period_error_s;
  // The metrics are computed on the writer's thread, just before the end is written; the
  // samples' buffer goes back to the runner then.
  writer_.EndTrial(trial_, outcome, [samples = end.samples](storage::TrialOutcome& stored) {
    try {
      stored.metrics = samples->ComputeMetrics();
    } catch (...) {
      samples->in_use.store(false, std::memory_order_release);
      throw;  // recorded by the writer; the end is stored without metrics
    }
    samples->in_use.store(false, std::memory_order_release);
  });
}

}  // namespace hsc::app
