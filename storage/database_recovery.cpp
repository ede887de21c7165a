#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/audit_log.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"

// What `Database::Open` repairs before anything else: recovery files imported, then trials and
// sessions left running made incomplete (ARCHITECTURE §5).

namespace hsc::storage {

// Recovery files first, then what is still running becomes incomplete. In this order a trial
// whose end was in a file gets that end (complete, aborted) instead of a spurious `incomplete`,
// and a trial that really was interrupted is marked with all its samples in. A file that cannot
// be imported now (a full disk) meets its trial `incomplete` at a later open; its end is still
// applied then, because recovery leaves `ended_at` empty (TrialStore::FinishRecovered).
void Database::Recover() {
  recovery_.files = ImportRecoveryFiles(*connection_, path_);
  recovery_.problems = recovery_.files.problems;
  try {
    MarkInterrupted();
  } catch (const DiskFullError& e) {
    recovery_.trials_made_incomplete.clear();
    recovery_.sessions_made_incomplete.clear();
    recovery_.problems.push_back(std::string(e.what()) +
                                 "; trials and sessions left running stay so until an open "
                                 "with room marks them incomplete");
  }
}

namespace {

// Rows of one table that an open finds `running`: the program ended during them.
struct LeftRunning {
  const char* select_sql;  ///< Their ids and their owners' ids.
  const char* mark_sql;    ///< Makes the row ?1 incomplete with the reason ?2.
  const char* reason;
  const char* what;  ///< The audit event's kind.
  std::optional<std::int64_t> AuditEvent::*id;
  std::optional<std::int64_t> AuditEvent::*owner;
};

constexpr LeftRunning kTrialsLeftRunning{
    "SELECT trial_id, session_id FROM trials WHERE status = 'running'",
    "UPDATE trials SET status = 'incomplete', status_reason = ?2 WHERE trial_id = ?1",
    "the program ended during the trial; samples committed before are kept",
    "trial incomplete",
    &AuditEvent::trial_id,
    &AuditEvent::session_id};

constexpr LeftRunning kSessionsLeftRunning{
    "SELECT session_id, participant_id FROM sessions WHERE status = 'running'",
    "UPDATE sessions SET status = 'incomplete', status_reason = ?2 WHERE session_id = ?1",
    "the program ended during the session",
    "session incomplete",
    &AuditEvent::session_id,
    &AuditEvent::participant_id};

// Marks every such row incomplete, each with its audit event; returns their ids.
std::vector<std::int64_t> MarkIncomplete(Connection& c, const LeftRunning& rows, UtcTime now) {
  Statement running(c, rows.select_sql);
  Statement mark(c, rows.mark_sql);
  std::vector<std::pair<std::int64_t, std::int64_t>> found;
  while (running.Step()) found.emplace_back(running.Int(0), running.Int(1));
  std::vector<std::int64_t> marked;
  for (const auto& [id, owner] : found) {
    mark.Bind(1, id).Bind(2, rows.reason);
    mark.Run();
    AuditEvent e;
    e.at = now;
    e.who = "hsc recovery";
    e.what = rows.what;
    e.why = "found running when the database was opened";
    e.*rows.id = id;
    e.*rows.owner = owner;
    storage::AppendEvent(c, e);
    marked.push_back(id);
  }
  return marked;
}

}  // namespace

void Database::MarkInterrupted() {
  Connection& c = *connection_;
  Transaction transaction(c);
  const UtcTime now = base::NowUtc();
  const std::vector<std::int64_t> trials = MarkIncomplete(c, kTrialsLeftRunning, now);
  recovery_.trials_made_incomplete.insert(recovery_.trials_made_incomplete.end(), trials.begin(),
                                          trials.end());
  const std::vector<std::int64_t> sessions = MarkIncomplete(c, kSessionsLeftRunning, now);
  recovery_.sessions_made_incomplete.insert(recovery_.sessions_made_incomplete.end(),
                                            sessions.begin(), sessions.end());
  transaction.Commit();
}

}  // namespace hsc::storage
