#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hsc/core/records/device_sample.hpp"
#include "hsc/storage/records.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

class Connection;

/// What a TrialWriter could not commit of one trial when it stopped (e.g. the disk was full),
/// as carried to the next Database::Open by a recovery file.
struct RecoveryData {
  /// 0 when the writer could not write the trial row either: `row` then holds it.
  std::int64_t trial_id = 0;
  /// Which trial that is, checked against the trial row at import so that a file never goes
  /// into another database's trial of the same id; session_id 0 when the writer did not know.
  std::int64_t session_id = 0;
  int set_number = 0;
  int trial_number = 0;
  int attempt = 0;
  /// The trial row the writer could not insert (a full disk at the trial's start, or a row the
  /// database refused): the import inserts it first, or finds it inserted by an earlier import
  /// of the same file. Its session, set, trial and attempt are the fields above.
  std::optional<TrialRecord> row;
  std::int64_t first_seq = 0;  ///< `seq` of samples[0]; the others follow one by one
  std::vector<SampleRecord> samples;
  /// Position of device_samples[0] among the trial's device samples, 0-based.
  std::int64_t first_device_index = 0;
  std::vector<core::DeviceSample> device_samples;
  DeviceEncoding device_encoding = DeviceEncoding::kRawFloat32;  ///< how the import stores them
  std::optional<TrialOutcome> outcome;  ///< the trial's end, when it was not committed either
  std::int64_t samples_dropped = 0;     ///< the end's dropped counts (used with the outcome)
  std::int64_t device_samples_dropped = 0;
  std::string reason;  ///< why it was not committed (the writer's last error)
};

/// A recovery file that is not a complete file of a known version: a torn write, a wrong
/// checksum, another kind of file. It is never imported and never deleted.
class RecoveryFileError : public StorageError {
 public:
  using StorageError::StorageError;
};

/// `<database>.recovery`, the directory beside the database that holds its recovery files.
std::filesystem::path RecoveryDirectory(const std::filesystem::path& database);

/// The bytes of a recovery file (format in storage/README.md, "Recovery files").
std::vector<std::uint8_t> EncodeRecoveryFile(const RecoveryData& data);

/// Checks and unpacks the bytes of a recovery file; `name` is used in messages.
/// @throws RecoveryFileError naming the file and what was wrong (magic, version, size, checksum).
RecoveryData DecodeRecoveryFile(std::span<const std::uint8_t> bytes, const std::string& name);

/// Writes `<directory>/<trial_id>-<n>.hscrec` (n the first free number, from 1): the bytes go to
/// a `.tmp` file that is fsync'd, then renamed, then the directory is fsync'd. Creates the
/// directory when needed (and fsyncs its parent). Returns the file's path.
/// @throws StorageError naming the file and the system's reason (e.g. no space left on device),
/// after removing what it had written.
std::filesystem::path WriteRecoveryFile(const std::filesystem::path& directory,
                                        const RecoveryData& data);

/// Reads and checks a recovery file.
/// @throws RecoveryFileError for a file that fails its checks; StorageError when it cannot be
/// read.
RecoveryData ReadRecoveryFile(const std::filesystem::path& file);

/// One recovery file imported by Database::Open.
struct RecoveredFile {
  std::filesystem::path file;
  std::int64_t trial_id = 0;
  std::int64_t samples_added = 0;           ///< filter samples not in the database before
  std::int64_t device_samples_added = 0;    ///< device samples not in the database before
  std::int64_t samples_already_stored = 0;  ///< in the file and already in the database: skipped
  std::int64_t device_samples_already_stored = 0;
  bool outcome_applied = false;  ///< the file's trial end was written to the trial
};

/// What importing the recovery files of a database did.
struct RecoveryFilesReport {
  std::vector<RecoveredFile> imported;  ///< imported and then deleted
  /// Failed their checks: renamed to `<file>.bad` (the new names), never deleted.
  std::vector<std::filesystem::path> set_aside;
  /// Could not be imported now (a full disk, a trial this database does not have): left as they
  /// are and tried again at the next open.
  std::vector<std::filesystem::path> kept;
  std::vector<std::string> problems;  ///< one message per file set aside or kept
};

/// Imports every recovery file of `database` (in RecoveryDirectory) whose trial exists, or whose
/// file carries the trial row (inserted `running` first), in one transaction per file: the samples
/// whose `seq` (filter) or device position is not stored yet are appended, the file's trial end is
/// applied when the trial is still `running` or was made `incomplete` by an earlier open (no end
/// time), an audit event "samples recovered" says what came from where, then the file is deleted.
/// Never throws for a file: what goes wrong is in the report.
RecoveryFilesReport ImportRecoveryFiles(Connection& connection,
                                        const std::filesystem::path& database);

}  // namespace hsc::storage
