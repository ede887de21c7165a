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

void Database::MarkInterrupted() {
  Connection& c = *connection_;
  Transaction transaction(c);
  const UtcTime now = base::NowUtc();
  {
    Statement running(c, "SELECT trial_id, session_id FROM trials WHERE status = 'running'");
    Statement mark(
        c, "UPDATE trials SET status = 'incomplete', status_reason = ?2 WHERE trial_id = ?1");
    std::vector<std::pair<std::int64_t, std::int64_t>> found;
    while (running.Step()) found.emplace_back(running.Int(0), running.Int(1));
    for (const auto& [trial, session] : found) {
      mark.Bind(1, trial).Bind(
          2, "the program ended during the trial; samples committed before are kept");
      mark.Run();
      AuditEvent e;
      e.at = now;
      e.who = "hsc recovery";
      e.what = "trial incomplete";
      e.why = "found running when the database was opened";
      e.session_id = session;
      e.trial_id = trial;
      storage::AppendEvent(c, e);
      recovery_.trials_made_incomplete.push_back(trial);
    }
  }
  {
    Statement running(c,
                      "SELECT session_id, participant_id FROM sessions WHERE status = 'running'");
    Statement mark(
        c, "UPDATE sessions SET status = 'incomplete', status_reason = ?2 WHERE session_id = ?1");
    std::vector<std::pair<std::int64_t, std::int64_t>> found;
    while (running.Step()) found.emplace_back(running.Int(0), running.Int(1));
    for (const auto& [session, participant] : found) {
      mark.Bind(1, session).Bind(2, "the program ended during the session");
      mark.Run();
      AuditEvent e;
      e.at = now;
      e.who = "hsc recovery";
      e.what = "session incomplete";
      e.why = "found running when the database was opened";
      e.participant_id = participant;
      e.session_id = session;
      storage::AppendEvent(c, e);
      recovery_.sessions_made_incomplete.push_back(session);
    }
  }
  transaction.Commit();
}

}  // namespace hsc::storage
