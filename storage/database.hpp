#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hsc/core/records/device_sample.hpp"
#include "hsc/storage/audit_log.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/records.hpp"
#include "hsc/storage/recovery_file.hpp"

namespace hsc::storage {

class Connection;
class DatabaseLock;
class TrialStore;

/// Reads trials' samples on a connection of its own, so that another thread can read while the
/// Database's own thread goes on: WAL lets readers run beside the writer, and the connection is
/// `query_only`, so it can never write. Made by Database::OpenSampleReader; one thread at a time
/// uses a reader. Each read sees what was committed when it began.
class SampleReader {
 public:
  SampleReader(SampleReader&&) noexcept;
  SampleReader& operator=(SampleReader&&) noexcept;
  ~SampleReader();

  /// As Database::LoadSamples.
  std::vector<SampleRecord> LoadSamples(std::int64_t trial_id);
  /// As Database::LoadDeviceSamples.
  std::vector<core::DeviceSample> LoadDeviceSamples(std::int64_t trial_id);

 private:
  friend class Database;
  explicit SampleReader(std::unique_ptr<Connection> connection);

  std::unique_ptr<Connection> connection_;
};

/// How to open the clinic's database.
struct OpenOptions {
  /// Name written into the lock file, shown to a second program ("in use by …").
  std::string program = "hsc";
  /// Create the file when it does not exist (otherwise a missing file is an error).
  bool create = true;
  /// Run `PRAGMA quick_check` before use; a failing file is refused.
  bool check_integrity = true;
  /// Cap the file at this many pages from the start, before recovery (a guard for a small disk;
  /// see SetMaxPageCount). Empty: no cap.
  std::optional<std::int64_t> max_page_count = std::nullopt;
};

/// What opening the database repaired.
struct RecoveryReport {
  std::vector<std::int64_t> trials_made_incomplete;    ///< were `running`: the program had died
  std::vector<std::int64_t> sessions_made_incomplete;  ///< likewise
  /// Recovery files a TrialWriter left when it could not commit (imported first).
  RecoveryFilesReport files;
  /// What recovery could not do (a file set aside or kept, a full disk); the open still
  /// succeeded and nothing committed was harmed. Empty when all went well.
  std::vector<std::string> problems;
};

/// The clinic's database, held by one program for its sessions.
///
/// Opening checks, in this order and before writing anything: the path is a file in an existing,
/// writable directory; no other program holds it (an flock on `<path>.lock`); an existing file is
/// an SQLite database whose schema is not newer than this program's; it passes a quick integrity
/// check. Then it turns on WAL, `synchronous=FULL` and foreign keys, migrates forward and
/// recovers: first it imports the recovery files a TrialWriter left beside the database (see
/// ImportRecoveryFiles), then trials and sessions still `running` become `incomplete` (samples
/// kept, audited). Recovery that meets a full disk is reported in recovery().problems, the files
/// are kept for the next open, and the open succeeds.
///
/// Every method runs on the calling thread and waits on disk: none is for the control thread
/// (that is TrialWriter's job). Not thread-safe: one thread uses a Database.
class Database {
 public:
  /// @throws StorageError (and its kinds NotADatabaseError, SchemaTooNewError,
  /// DatabaseInUseError) naming the file, what was found and what was expected.
  static Database Open(const std::filesystem::path& path, const OpenOptions& options = {});

  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  ~Database();

  const std::filesystem::path& path() const { return path_; }
  int schema_version() const;
  const RecoveryReport& recovery() const { return recovery_; }

  // --- studies and concealed allocation ----------------------------------------------------

  /// Creates a study; computes the protocol's SHA-256; audits "study creation".
  /// @throws std::invalid_argument for an empty code or a protocol that is not a JSON object;
  /// StorageError for a code already used.
  StudyRecord CreateStudy(const StudyRecord& study, const Actor& actor);
  std::vector<StudyRecord> ListStudies();
  std::optional<StudyRecord> FindStudy(const std::string& code);

  /// Imports the statistician's allocation table once per study and stores its hash (the seed
  /// never comes here). Rows are concealed from then on: nothing lists them.
  /// @throws std::invalid_argument for an empty table, a duplicate (stratum, sequence), or a
  /// study that already has one.
  void ImportAllocationTable(std::int64_t study_id, std::span<const AllocationRow> rows,
                             const std::string& table_sha256, const Actor& actor);

  /// Enrols a consented participant: inserts them, reveals exactly the next unrevealed row of
  /// their stratum (lowest sequence), assigns its group, and audits "enrolment", "consent" and
  /// "allocation reveal", all in one transaction. Returns the stored participant with id and
  /// group_code.
  /// @throws std::invalid_argument for a bad code, no consent version, or a used code;
  /// StorageError when the study has no allocation table or the stratum is exhausted.
  ParticipantRecord EnrolParticipant(const ParticipantRecord& participant, const Actor& actor);

  /// Records a withdrawal (kept data stays); audits "withdrawal".
  /// @throws std::invalid_argument without a reason; StorageError for an unknown or already
  /// withdrawn participant.
  void WithdrawParticipant(std::int64_t participant_id, UtcTime when, const std::string& reason,
                           const Actor& actor);

  std::vector<ParticipantRecord> ListParticipants(std::int64_t study_id);
  std::optional<ParticipantRecord> FindParticipant(std::int64_t study_id, const std::string& code);

  // --- sessions -----------------------------------------------------------------------------

  /// Inserts a session with status `running`; audits "session start".
  /// @throws std::invalid_argument for a session number below 1 or setup JSON that is not an
  /// object; StorageError for a withdrawn or unknown participant.
  SessionRecord StartSession(const SessionRecord& session, const Actor& actor);

  /// Ends a running session; audits "session end".
  /// @throws std::invalid_argument for `running` or a non-complete end without reason.
  void EndSession(std::int64_t session_id, SessionStatus status, const std::string& reason,
                  const Actor& actor);

  /// Closes as complete an interrupted session (`incomplete`, or still `running`) whose every
  /// trial was stored before the program ended; keeps its end time if it has one; audits
  /// "session end" with the status it had.
  /// @throws StorageError for an unknown session or one already complete or aborted.
  void CompleteInterruptedSession(std::int64_t session_id, const std::string& reason,
                                  const Actor& actor);

  SessionRecord GetSession(std::int64_t session_id);
  /// Sessions of a participant by session number, then start.
  std::vector<SessionRecord> ListSessions(std::int64_t participant_id);
  /// Distinct session numbers the participant has completed, ascending (the resume cursor).
  std::vector<int> CompletedSessionNumbers(std::int64_t participant_id);

  // --- trials (synchronous; the control thread uses TrialWriter) ------------------------------

  std::int64_t BeginTrial(const TrialRecord& trial);
  void AppendSamples(std::int64_t trial_id, std::int64_t first_seq,
                     std::span<const SampleRecord> samples,
                     const DeviceSampleChunk* device = nullptr,
                     std::int64_t device_chunk_index = 0);
  void EndTrial(std::int64_t trial_id, const TrialOutcome& outcome);

  TrialRecord GetTrial(std::int64_t trial_id);
  std::vector<TrialRecord> ListTrialsOfSession(std::int64_t session_id);
  std::vector<TrialRecord> ListTrialsOfParticipant(std::int64_t participant_id);
  /// The filter samples of a trial in tick order (for replay and offline re-evaluation).
  std::vector<SampleRecord> LoadSamples(std::int64_t trial_id);
  /// The 1 kHz device samples of a trial in order, decoded: the stored members only, time_s
  /// since the trial's start (record_fields.hpp, kDeviceSampleFields).
  std::vector<core::DeviceSample> LoadDeviceSamples(std::int64_t trial_id);
  /// Another, read-only connection to this file for reading samples on another thread (the
  /// exports read trials on two threads).
  /// @throws StorageError naming the file when SQLite cannot open it.
  SampleReader OpenSampleReader() const;

  // --- audit log ----------------------------------------------------------------------------

  /// Appends an event (notes, forced schedule overrides, exports, …).
  std::int64_t AppendEvent(const AuditEvent& event);
  std::vector<AuditEvent> ListEvents(const EventFilter& filter = {});

  // --- maintenance --------------------------------------------------------------------------

  /// `PRAGMA integrity_check` result lines ("ok" when sound).
  std::vector<std::string> IntegrityCheck();
  /// Caps the file at `pages` pages for this connection (a guard for a small disk).
  void SetMaxPageCount(std::int64_t pages);

  /// The connection, for storage's own components (export, writer set-up).
  Connection& connection() { return *connection_; }

 private:
  Database(std::filesystem::path path, std::unique_ptr<DatabaseLock> lock,
           std::unique_ptr<Connection> connection);
  void Recover();
  void MarkInterrupted();
  TrialStore& trials();

  std::filesystem::path path_;
  std::unique_ptr<DatabaseLock> lock_;
  std::unique_ptr<Connection> connection_;
  std::unique_ptr<TrialStore> trial_store_;
  RecoveryReport recovery_;
};

/// Applies the pragmas every connection of this program uses: WAL, synchronous=FULL, foreign
/// keys on.
/// @throws StorageError when the file does not accept WAL.
void ConfigureConnection(Connection& connection);

}  // namespace hsc::storage
