#include <algorithm>
#include <charconv>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>
#include <utility>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/audit_log.hpp"
#include "hsc/storage/detail/durable_file.hpp"
#include "hsc/storage/detail/recovery_codec.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/trial_store.hpp"

// Importing a database's recovery files at its open (ARCHITECTURE §5): in trial order, one
// transaction per file, what is stored already skipped, a bad file set aside and never deleted.

namespace hsc::storage {

namespace fs = std::filesystem;

using detail::kExtension;
using detail::kTempExtension;
using detail::OutcomeJson;
using detail::SyncDirectory;

namespace {

// Device samples of an import go in chunks of this many (the writer's default chunk).
constexpr std::size_t kImportDeviceChunk = 1000;

// (trial id, number) from "<trial>-<n>.hscrec…"; files named otherwise sort last.
std::tuple<std::int64_t, std::int64_t, std::string> SortKey(const fs::path& file) {
  const std::string name = file.filename().string();
  std::int64_t trial = 0;
  std::int64_t n = 0;
  const char* begin = name.data();
  const char* end = name.data() + name.size();
  auto [dash, e1] = std::from_chars(begin, end, trial);
  if (e1 == std::errc() && dash < end && *dash == '-') {
    auto [dot, e2] = std::from_chars(dash + 1, end, n);
    if (e2 == std::errc() && dot < end && *dot == '.') return {trial, n, name};
  }
  return {INT64_MAX, INT64_MAX, name};
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

fs::path SetAside(const fs::path& file) {
  fs::path target = file.string() + ".bad";
  for (int k = 2; fs::exists(target); ++k)
    target = file.string() + "." + std::to_string(k) + ".bad";
  fs::rename(file, target);
  SyncDirectory(file.parent_path());
  return target;
}

struct ImportCounts {
  std::int64_t samples_added = 0;
  std::int64_t samples_skipped = 0;
  std::int64_t device_added = 0;
  std::int64_t device_skipped = 0;
  bool outcome_applied = false;
};

// One file's import inside its own transaction. Returns why it was not imported when this
// database has no such trial (empty when it was imported).
// A file without a trial id carries the trial row: it is inserted first and data.trial_id set.
std::string ImportOne(Connection& c, TrialStore& store, const fs::path& file, RecoveryData& data,
                      ImportCounts& counts) {
  Transaction transaction(c);
  std::int64_t session_id = 0;
  std::string status;
  bool has_end = false;
  std::string row_note;
  if (data.trial_id == 0) {
    if (!data.row) return "recovery file " + file.string() + " names no trial; it is kept";
    // The row the writer could not insert. Found by its identity when an earlier import of this
    // file committed but could not delete it; inserted otherwise.
    Statement same(c,
                   "SELECT trial_id FROM trials WHERE session_id = ?1 AND set_number = ?2 AND "
                   "trial_number = ?3 AND attempt = ?4 AND started_at = ?5");
    same.Bind(1, data.row->session_id)
        .Bind(2, data.row->set_number)
        .Bind(3, data.row->trial_number)
        .Bind(4, data.row->attempt)
        .Bind(5, base::FormatUtc(data.row->started_at));
    if (same.Step()) {
      data.trial_id = same.Int(0);
    } else {
      try {
        data.trial_id = store.Begin(*data.row);
      } catch (const std::invalid_argument& e) {
        return "recovery file " + file.string() + " holds a trial row this database refuses (" +
               e.what() + "); it is kept";
      }
      row_note = ", whose row was not written when it ran (" + data.reason + ")";
    }
  }
  {
    Statement trial(c,
                    "SELECT session_id, status, ended_at IS NOT NULL, set_number, trial_number, "
                    "attempt FROM trials WHERE trial_id = ?");
    trial.Bind(1, data.trial_id);
    const std::string name =
        "recovery file " + file.string() + " is for trial " + std::to_string(data.trial_id);
    if (!trial.Step()) return name + ", which this database does not have; it is kept";
    session_id = trial.Int(0);
    status = trial.Text(1);
    has_end = trial.Int(2) != 0;
    auto key = [](std::int64_t session, std::int64_t set, std::int64_t t, std::int64_t a) {
      return "(session " + std::to_string(session) + ", set " + std::to_string(set) + ", trial " +
             std::to_string(t) + ", attempt " + std::to_string(a) + ")";
    };
    const std::string ours = key(session_id, trial.Int(3), trial.Int(4), trial.Int(5));
    const std::string theirs =
        key(data.session_id, data.set_number, data.trial_number, data.attempt);
    if (data.session_id != 0 && ours != theirs) {
      return name + " " + theirs + ", but this database's trial " + std::to_string(data.trial_id) +
             " is " + ours + "; it is kept";
    }
  }
  // Filter samples are identified by their seq: those already stored are skipped.
  std::set<std::int64_t> stored;
  if (!data.samples.empty()) {
    Statement select(c, "SELECT seq FROM samples WHERE trial_id = ?1 AND seq BETWEEN ?2 AND ?3");
    select.Bind(1, data.trial_id)
        .Bind(2, data.first_seq)
        .Bind(3, data.first_seq + static_cast<std::int64_t>(data.samples.size()) - 1);
    while (select.Step()) stored.insert(select.Int(0));
  }
  for (std::size_t i = 0; i < data.samples.size(); ++i) {
    const std::int64_t seq = data.first_seq + static_cast<std::int64_t>(i);
    if (stored.count(seq) != 0) {
      ++counts.samples_skipped;
      continue;
    }
    store.InsertSample(data.trial_id, seq, data.samples[i]);
    ++counts.samples_added;
  }
  // Device samples are identified by their position in the trial's stream: the first
  // `stored_count` positions are in the database already.
  std::int64_t stored_count = 0;
  std::int64_t next_chunk = 0;
  {
    Statement select(c,
                     "SELECT coalesce(sum(count), 0), coalesce(max(chunk) + 1, 0) "
                     "FROM device_samples WHERE trial_id = ?");
    select.Bind(1, data.trial_id);
    select.Step();
    stored_count = select.Int(0);
    next_chunk = select.Int(1);
  }
  const auto total = static_cast<std::int64_t>(data.device_samples.size());
  const std::int64_t skip =
      std::clamp<std::int64_t>(stored_count - data.first_device_index, 0, total);
  counts.device_skipped = skip;
  std::span<const core::DeviceSample> fresh =
      std::span(data.device_samples).subspan(static_cast<std::size_t>(skip));
  while (!fresh.empty()) {
    const std::size_t n = std::min(fresh.size(), kImportDeviceChunk);
    store.InsertDeviceChunk(data.trial_id, next_chunk++,
                            EncodeDeviceChunk(fresh.first(n), data.device_encoding));
    counts.device_added += static_cast<std::int64_t>(n);
    fresh = fresh.subspan(n);
  }
  nlohmann::json details = {{"file", file.string()},
                            {"samples_in_file", data.samples.size()},
                            {"samples_added", counts.samples_added},
                            {"device_samples_in_file", data.device_samples.size()},
                            {"device_samples_added", counts.device_added},
                            {"first_seq", data.first_seq},
                            {"first_device_index", data.first_device_index},
                            {"written_because", data.reason}};
  if (!row_note.empty()) details["trial_row"] = "inserted from the file";
  if (data.first_device_index > stored_count && total > 0) {
    details["device_gap"] = data.first_device_index - stored_count;
  }
  if (data.outcome) {
    std::string not_applied;
    try {
      counts.outcome_applied = store.FinishRecovered(
          data.trial_id, *data.outcome, data.samples_dropped, data.device_samples_dropped);
      if (!counts.outcome_applied) {
        not_applied = "the trial is " + status + (has_end ? " with an end time" : "");
      }
    } catch (const std::invalid_argument& e) {
      not_applied = e.what();
    }
    details["outcome"] = counts.outcome_applied ? "applied" : "not applied: " + not_applied;
    // Never lost: an end that is not applied stays readable in the audit log.
    if (!counts.outcome_applied) details["outcome_json"] = OutcomeJson(*data.outcome);
  }
  AuditEvent event;
  event.who = "hsc recovery";
  event.what = "samples recovered";
  event.why = "recovered " + std::to_string(counts.samples_added + counts.device_added) +
              " samples of trial " + std::to_string(data.trial_id) + row_note + " from " +
              file.string() + (counts.outcome_applied ? ", and the trial's end" : "");
  event.session_id = session_id;
  event.trial_id = data.trial_id;
  event.details_json = details.dump();
  AppendEvent(c, event);
  transaction.Commit();
  return {};
}

}  // namespace

RecoveryFilesReport ImportRecoveryFiles(Connection& connection, const fs::path& database) {
  RecoveryFilesReport report;
  const fs::path directory = RecoveryDirectory(database);
  std::error_code error;
  if (!fs::exists(directory, error)) return report;
  if (!fs::is_directory(directory, error)) {
    report.problems.push_back("recovery path " + directory.string() +
                              " is not a directory; nothing was imported from it");
    return report;
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(directory, error)) {
    const std::string name = entry.path().filename().string();
    // A `.tmp` is a file whose writer stopped before the rename: imported when it checks out.
    if (entry.is_regular_file() && (EndsWith(name, kExtension) || EndsWith(name, kTempExtension))) {
      files.push_back(entry.path());
    }
  }
  if (error) {
    report.problems.push_back("cannot list the recovery directory " + directory.string() + ": " +
                              error.message());
  }
  std::sort(files.begin(), files.end(),
            [](const fs::path& a, const fs::path& b) { return SortKey(a) < SortKey(b); });
  TrialStore store(connection);
  for (const fs::path& file : files) {
    RecoveryData data;
    try {
      data = ReadRecoveryFile(file);
    } catch (const RecoveryFileError& e) {
      std::string message = e.what();
      try {
        const fs::path aside = SetAside(file);
        report.set_aside.push_back(aside);
        message += "; it was not imported and is kept as " + aside.string();
      } catch (const std::exception& rename_error) {
        report.kept.push_back(file);
        message += "; it was not imported, and could not be renamed aside (" +
                   std::string(rename_error.what()) + ")";
      }
      report.problems.push_back(message);
      try {
        AuditEvent event;
        event.who = "hsc recovery";
        event.what = "recovery file refused";
        event.why = message;
        AppendEvent(connection, event);
      } catch (const std::exception&) {
        // A full disk: the report still says it.
      }
      continue;
    } catch (const std::exception& e) {
      report.kept.push_back(file);
      report.problems.push_back(std::string(e.what()) + "; it is kept for the next open");
      continue;
    }
    ImportCounts counts;
    try {
      const std::string refused = ImportOne(connection, store, file, data, counts);
      if (!refused.empty()) {
        report.kept.push_back(file);
        report.problems.push_back(refused);
        continue;
      }
    } catch (const std::exception& e) {
      // A full disk (or another refusal): rolled back, the file stays for the next open.
      report.kept.push_back(file);
      report.problems.push_back("recovery file " + file.string() + " could not be imported (" +
                                e.what() + "); it is kept and tried again at the next open");
      continue;
    }
    report.imported.push_back({file, data.trial_id, counts.samples_added, counts.device_added,
                               counts.samples_skipped, counts.device_skipped,
                               counts.outcome_applied});
    // Committed: the file has done its job. Should removing it fail, the next open imports it
    // again and finds every sample stored already.
    if (!fs::remove(file, error) || error) {
      report.problems.push_back("recovery file " + file.string() +
                                " was imported but could not be deleted: " + error.message());
    }
  }
  try {
    SyncDirectory(directory);
  } catch (const StorageError& e) {
    report.problems.push_back(e.what());
  }
  if (fs::is_empty(directory, error)) fs::remove(directory, error);
  return report;
}

}  // namespace hsc::storage
