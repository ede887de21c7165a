#include "hsc/storage/trial_store.hpp"

#include <stdexcept>
#include <string>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/audit_log.hpp"
#include "hsc/storage/json_object.hpp"
#include "hsc/storage/record_sql.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

namespace {

// The statements come from the field tables (ARCHITECTURE §5, record_fields.hpp).
std::string FinishSet() {
  return "UPDATE trials SET " + Assignments<TrialRecord>(kTrialFields, FieldSet::kAtEnd, 2);
}

// Every row of "SELECT <the fields> <rest>", ?1 bound to `key`.
template <typename Record, std::size_t N>
std::vector<Record> SelectAll(Connection& connection, const std::array<Field<Record>, N>& fields,
                              const std::string& rest, std::int64_t key) {
  Statement select(connection, "SELECT " + ColumnList<Record>(fields) + rest);
  select.Bind(1, key);
  std::vector<Record> rows;
  while (select.Step()) ReadFields<Record>(select, 0, fields, rows.emplace_back());
  return rows;
}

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
                    "INSERT INTO trials (" +
                        ColumnList<TrialRecord>(kTrialFields, FieldSet::kAtStart) + ") VALUES (" +
                        Placeholders<TrialRecord>(kTrialFields, FieldSet::kAtStart) + ")"),
      insert_sample_(connection, "INSERT INTO samples (trial_id, seq, " +
                                     ColumnList<SampleRecord>(kSampleFields) + ") VALUES (?, ?, " +
                                     Placeholders<SampleRecord>(kSampleFields) + ")"),
      insert_device_(connection,
                     "INSERT INTO device_samples (trial_id, chunk, t0_s, count, encoding, data) "
                     "VALUES (?, ?, ?, ?, ?, ?)"),
      finish_trial_(connection, FinishSet() + " WHERE trial_id = ?1 AND status = 'running'"),
      finish_recovered_(connection, FinishSet() +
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
  TrialRecord row = trial;
  row.status = core::TrialStatus::kRunning;
  if (row.started_at == UtcTime{}) row.started_at = base::NowUtc();
  BindFields<TrialRecord>(insert_trial_, 1, kTrialFields, row, FieldSet::kAtStart);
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
  insert_sample_.Bind(1, trial_id).Bind(2, seq);
  BindFields<SampleRecord>(insert_sample_, 3, kSampleFields, s);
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
  if (outcome.status == core::TrialStatus::kRunning) {
    throw std::invalid_argument(
        "trial " + std::to_string(trial_id) +
        " outcome is \"running\"; expected complete, aborted or incomplete");
  }
  if (outcome.status != core::TrialStatus::kComplete && outcome.reason.empty()) {
    throw std::invalid_argument("trial " + std::to_string(trial_id) + " ended " +
                                std::string(ToString(outcome.status)) +
                                " without a reason; expected one");
  }
  TrialRecord end;
  end.ended_at = outcome.ended_at == UtcTime{} ? base::NowUtc() : outcome.ended_at;
  end.status = outcome.status;
  end.status_reason = outcome.reason;
  end.metrics = outcome.metrics;
  end.timing = outcome.timing;
  end.samples_dropped = samples_dropped;
  end.device_samples_dropped = device_samples_dropped;
  update.Bind(1, trial_id);
  BindFields<TrialRecord>(update, 2, kTrialFields, end, FieldSet::kAtEnd);
  update.Run();
  if (connection_.Changes() != 1) return false;
  if (outcome.status != core::TrialStatus::kComplete) {
    AuditEvent event;
    event.at = *end.ended_at;
    event.who = outcome.actor.who.empty() ? "hsc" : outcome.actor.who;
    event.what = outcome.status == core::TrialStatus::kAborted ? "trial abort" : "trial incomplete";
    event.why = outcome.reason;
    event.trial_id = trial_id;
    AppendEvent(connection_, event);
  }
  return true;
}

std::vector<TrialRecord> ReadTrials(Connection& connection, const char* where, std::int64_t key) {
  return SelectAll(connection, kTrialFields,
                   std::string(" FROM trials WHERE ") + where +
                       " ORDER BY started_at, set_number, trial_number, attempt, trial_id",
                   key);
}

std::vector<SampleRecord> ReadSamples(Connection& connection, std::int64_t trial_id) {
  return SelectAll(connection, kSampleFields, " FROM samples WHERE trial_id = ?1 ORDER BY seq",
                   trial_id);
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

std::vector<core::DeviceSample> ReadDeviceSamples(Connection& connection, std::int64_t trial_id) {
  std::vector<core::DeviceSample> samples;
  for (const DeviceSampleChunk& chunk : ReadDeviceChunks(connection, trial_id)) {
    const auto decoded = DecodeDeviceChunk(chunk);
    samples.insert(samples.end(), decoded.begin(), decoded.end());
  }
  return samples;
}

}  // namespace hsc::storage
