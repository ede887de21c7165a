#include "hsc/storage/trial_store.hpp"

#include <stdexcept>
#include <string>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/audit_log.hpp"
#include "hsc/storage/json_object.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

namespace {

constexpr const char* kTrialColumns =
    "trial_id, session_id, set_number, trial_number, attempt, assistance, shadow_criterion, "
    "parameters_json, started_at, ended_at, status, status_reason, success, time_to_success_s, "
    "balance_time_s, rms_error, ergodic_metric, pra, shadow_pra, actions, rejected_actions, "
    "ticks, tick_period_mean_s, tick_jitter_p99_s, tick_jitter_max_s, overruns, "
    "device_round_trip_p99_s, samples_dropped, device_samples_dropped";

constexpr const char* kFinishSet =
    "UPDATE trials SET status = ?2, status_reason = ?3, ended_at = ?4, "
    "success = ?5, time_to_success_s = ?6, balance_time_s = ?7, rms_error = ?8, "
    "ergodic_metric = ?9, pra = ?10, shadow_pra = ?11, actions = ?12, "
    "rejected_actions = ?13, ticks = ?14, tick_period_mean_s = ?15, "
    "tick_jitter_p99_s = ?16, tick_jitter_max_s = ?17, overruns = ?18, "
    "device_round_trip_p99_s = ?19, samples_dropped = ?20, device_samples_dropped = ?21";

void RequirePositive(int value, const char* field) {
  if (value < 1) {
    throw std::invalid_argument("trial " + std::string(field) + " " + std::to_string(value) +
                                " is invalid; expected 1 or more");
  }
}

}  // namespace

TrialStore::TrialStore(Connection& connection)
    : connection_(connection),
      insert_trial_(connection,
                    "INSERT INTO trials (session_id, set_number, trial_number, attempt, "
                    "assistance, shadow_criterion, parameters_json, started_at, status) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, 'running')"),
      insert_sample_(connection,
                     "INSERT INTO samples (trial_id, seq, t_s, theta_rad, theta_dot_rad_s, x_c_m, "
                     "x_c_dot_m_s, u_user_m_s2, u_c_m_s2, u_applied_m_s2, accepted, "
                     "criterion_value, shadow_accepted, shadow_value, handle_force_n) "
                     "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"),
      insert_device_(connection,
                     "INSERT INTO device_samples (trial_id, chunk, t0_s, count, encoding, data) "
                     "VALUES (?, ?, ?, ?, ?, ?)"),
      finish_trial_(connection,
                    std::string(kFinishSet) + " WHERE trial_id = ?1 AND status = 'running'"),
      finish_recovered_(connection, std::string(kFinishSet) +
                                        " WHERE trial_id = ?1 AND (status = 'running' OR "
                                        "(status = 'incomplete' AND ended_at IS NULL))") {}

std::int64_t TrialStore::Begin(const TrialRecord& trial) {
  RequirePositive(trial.set_number, "set_number");
  RequirePositive(trial.trial_number, "trial_number");
  RequirePositive(trial.attempt, "attempt");
  if (trial.assistance.empty()) {
    throw std::invalid_argument("trial assistance is empty; expected a mode such as \"none\"");
  }
  if (!IsJsonObject(trial.parameters_json)) {
    throw std::invalid_argument("trial parameters_json \"" + trial.parameters_json.substr(0, 80) +
                                "\" is not a JSON object");
  }
  const UtcTime started = trial.started_at == UtcTime{} ? base::NowUtc() : trial.started_at;
  insert_trial_.Bind(1, trial.session_id)
      .Bind(2, trial.set_number)
      .Bind(3, trial.trial_number)
      .Bind(4, trial.attempt)
      .Bind(5, trial.assistance)
      .Bind(6, trial.shadow_criterion)
      .Bind(7, trial.parameters_json)
      .Bind(8, base::FormatUtc(started));
  insert_trial_.Run();
  return connection_.LastInsertId();
}

void TrialStore::AppendChunk(std::int64_t trial_id, std::int64_t first_seq,
                             std::span<const SampleRecord> samples, const DeviceSampleChunk* device,
                             std::int64_t device_chunk_index) {
  Transaction transaction(connection_);
  std::int64_t seq = first_seq;
  for (const SampleRecord& s : samples) InsertSample(trial_id, seq++, s);
  if (device != nullptr && device->count > 0) {
    InsertDeviceChunk(trial_id, device_chunk_index, *device);
  }
  transaction.Commit();
}

void TrialStore::InsertSample(std::int64_t trial_id, std::int64_t seq, const SampleRecord& s) {
  insert_sample_.Bind(1, trial_id)
      .Bind(2, seq)
      .Bind(3, s.t_s)
      .Bind(4, s.theta_rad)
      .Bind(5, s.theta_dot_rad_s)
      .Bind(6, s.x_c_m)
      .Bind(7, s.x_c_dot_m_s)
      .Bind(8, s.u_user_m_s2)
      .Bind(9, s.u_c_m_s2)
      .Bind(10, s.u_applied_m_s2)
      .Bind(11, static_cast<std::int64_t>(s.accepted ? 1 : 0))
      .Bind(12, s.criterion_value)
      .Bind(13, s.shadow_accepted ? std::optional<std::int64_t>(*s.shadow_accepted ? 1 : 0)
                                  : std::nullopt)
      .Bind(14, s.shadow_value)
      .Bind(15, s.handle_force_n);
  insert_sample_.Run();
}

void TrialStore::InsertDeviceChunk(std::int64_t trial_id, std::int64_t chunk_index,
                                   const DeviceSampleChunk& chunk) {
  insert_device_.Bind(1, trial_id)
      .Bind(2, chunk_index)
      .Bind(3, chunk.t0_s)
      .Bind(4, chunk.count)
      .Bind(5, ToString(chunk.encoding))
      .BindBlob(6, chunk.data);
  insert_device_.Run();
}

void TrialStore::Finish(std::int64_t trial_id, const TrialOutcome& outcome,
                        std::int64_t samples_dropped, std::int64_t device_samples_dropped) {
  Transaction transaction(connection_);
  if (!Apply(finish_trial_, trial_id, outcome, samples_dropped, device_samples_dropped)) {
    throw StorageError("database " + connection_.path().string() + ": trial " +
                       std::to_string(trial_id) + " is not running; it cannot be ended again");
  }
  transaction.Commit();
}

bool TrialStore::FinishRecovered(std::int64_t trial_id, const TrialOutcome& outcome,
                                 std::int64_t samples_dropped,
                                 std::int64_t device_samples_dropped) {
  return Apply(finish_recovered_, trial_id, outcome, samples_dropped, device_samples_dropped);
}

bool TrialStore::Apply(Statement& update, std::int64_t trial_id, const TrialOutcome& outcome,
                       std::int64_t samples_dropped, std::int64_t device_samples_dropped) {
  if (outcome.status == TrialStatus::kRunning) {
    throw std::invalid_argument(
        "trial " + std::to_string(trial_id) +
        " outcome is \"running\"; expected complete, aborted or incomplete");
  }
  if (outcome.status != TrialStatus::kComplete && outcome.reason.empty()) {
    throw std::invalid_argument("trial " + std::to_string(trial_id) + " ended " +
                                ToString(outcome.status) + " without a reason; expected one");
  }
  const UtcTime ended = outcome.ended_at == UtcTime{} ? base::NowUtc() : outcome.ended_at;
  const TrialMetrics& m = outcome.metrics;
  const TimingQc& q = outcome.timing;
  update.Bind(1, trial_id)
      .Bind(2, ToString(outcome.status))
      .Bind(3, outcome.reason)
      .Bind(4, base::FormatUtc(ended))
      .Bind(5, m.success)
      .Bind(6, m.time_to_success_s)
      .Bind(7, m.balance_time_s)
      .Bind(8, m.rms_error)
      .Bind(9, m.ergodic_metric)
      .Bind(10, m.pra)
      .Bind(11, m.shadow_pra)
      .Bind(12, m.actions)
      .Bind(13, m.rejected_actions)
      .Bind(14, q.ticks)
      .Bind(15, q.tick_period_mean_s)
      .Bind(16, q.tick_jitter_p99_s)
      .Bind(17, q.tick_jitter_max_s)
      .Bind(18, q.overruns)
      .Bind(19, q.device_round_trip_p99_s)
      .Bind(20, samples_dropped)
      .Bind(21, device_samples_dropped);
  update.Run();
  if (connection_.Changes() != 1) return false;
  if (outcome.status != TrialStatus::kComplete) {
    AuditEvent event;
    event.at = ended;
    event.who = outcome.actor.who.empty() ? "hsc" : outcome.actor.who;
    event.what = outcome.status == TrialStatus::kAborted ? "trial abort" : "trial incomplete";
    event.why = outcome.reason;
    event.trial_id = trial_id;
    AppendEvent(connection_, event);
  }
  return true;
}

std::vector<TrialRecord> ReadTrials(Connection& connection, const char* where, std::int64_t key) {
  Statement select(connection, std::string("SELECT ") + kTrialColumns + " FROM trials WHERE " +
                                   where +
                                   " ORDER BY started_at, set_number, trial_number, attempt, "
                                   "trial_id");
  select.Bind(1, key);
  std::vector<TrialRecord> trials;
  while (select.Step()) {
    TrialRecord& t = trials.emplace_back();
    t.id = select.Int(0);
    t.session_id = select.Int(1);
    t.set_number = static_cast<int>(select.Int(2));
    t.trial_number = static_cast<int>(select.Int(3));
    t.attempt = static_cast<int>(select.Int(4));
    t.assistance = select.Text(5);
    t.shadow_criterion = select.Text(6);
    t.parameters_json = select.Text(7);
    t.started_at = base::ParseUtc(select.Text(8));
    if (!select.IsNull(9)) t.ended_at = base::ParseUtc(select.Text(9));
    t.status = ParseTrialStatus(select.Text(10));
    t.status_reason = select.Text(11);
    TrialMetrics& m = t.metrics;
    m.success = select.OptionalReal(12);
    m.time_to_success_s = select.OptionalReal(13);
    m.balance_time_s = select.OptionalReal(14);
    m.rms_error = select.OptionalReal(15);
    m.ergodic_metric = select.OptionalReal(16);
    m.pra = select.OptionalReal(17);
    m.shadow_pra = select.OptionalReal(18);
    m.actions = select.OptionalReal(19);
    m.rejected_actions = select.OptionalReal(20);
    TimingQc& q = t.timing;
    q.ticks = select.OptionalReal(21);
    q.tick_period_mean_s = select.OptionalReal(22);
    q.tick_jitter_p99_s = select.OptionalReal(23);
    q.tick_jitter_max_s = select.OptionalReal(24);
    q.overruns = select.OptionalReal(25);
    q.device_round_trip_p99_s = select.OptionalReal(26);
    t.samples_dropped = select.Int(27);
    t.device_samples_dropped = select.Int(28);
  }
  return trials;
}

std::vector<SampleRecord> ReadSamples(Connection& connection, std::int64_t trial_id) {
  Statement select(connection,
                   "SELECT t_s, theta_rad, theta_dot_rad_s, x_c_m, x_c_dot_m_s, u_user_m_s2, "
                   "u_c_m_s2, u_applied_m_s2, accepted, criterion_value, shadow_accepted, "
                   "shadow_value, handle_force_n FROM samples WHERE trial_id = ? ORDER BY seq");
  select.Bind(1, trial_id);
  std::vector<SampleRecord> samples;
  while (select.Step()) {
    SampleRecord& s = samples.emplace_back();
    s.t_s = select.Real(0);
    s.theta_rad = select.Real(1);
    s.theta_dot_rad_s = select.Real(2);
    s.x_c_m = select.Real(3);
    s.x_c_dot_m_s = select.Real(4);
    s.u_user_m_s2 = select.Real(5);
    s.u_c_m_s2 = select.Real(6);
    s.u_applied_m_s2 = select.Real(7);
    s.accepted = select.Int(8) != 0;
    s.criterion_value = select.OptionalReal(9);
    if (!select.IsNull(10)) s.shadow_accepted = select.Int(10) != 0;
    s.shadow_value = select.OptionalReal(11);
    s.handle_force_n = select.Real(12);
  }
  return samples;
}

std::vector<DeviceSampleChunk> ReadDeviceChunks(Connection& connection, std::int64_t trial_id) {
  Statement select(connection,
                   "SELECT t0_s, count, encoding, data FROM device_samples WHERE trial_id = ? "
                   "ORDER BY chunk");
  select.Bind(1, trial_id);
  std::vector<DeviceSampleChunk> chunks;
  while (select.Step()) {
    DeviceSampleChunk& c = chunks.emplace_back();
    c.t0_s = select.Real(0);
    c.count = select.Int(1);
    c.encoding = ParseDeviceEncoding(select.Text(2));
    c.data = select.Blob(3);
  }
  return chunks;
}

}  // namespace hsc::storage
