#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hsc/storage/records.hpp"

namespace hsc::storage {

class Database;

/// One column of an exported file, as the data dictionary describes it.
struct ColumnSpec {
  std::string name;
  std::string unit;  ///< SI unit, "1" for dimensionless, "" for text and identifiers
  std::string type;  ///< "integer", "number", "text", "datetime" (ISO 8601 UTC), "boolean" (0/1)
  std::string description;
};

/// The columns of each exported file, in the order they are written (stable across versions:
/// new columns are only ever appended).
const std::vector<ColumnSpec>& TrialsColumns();
const std::vector<ColumnSpec>& ParticipantsColumns();
const std::vector<ColumnSpec>& SessionsColumns();
const std::vector<ColumnSpec>& SampleColumns();
const std::vector<ColumnSpec>& DeviceSampleColumns();

struct ExportOptions {
  bool device_samples = false;  ///< also write `_device.csv` per trial (1 kHz samples)
  Actor actor = {};             ///< who exported (audited as "export")
};

struct ExportSummary {
  std::int64_t participants = 0;
  std::int64_t sessions = 0;
  std::int64_t trials = 0;
  std::int64_t samples = 0;
  std::int64_t device_samples = 0;
  std::int64_t files = 0;
  std::uintmax_t bytes = 0;  ///< total size of the files written
};

/// Exports one study for analysis into `directory` (created; it must not exist or be empty):
///   trials.csv        a row per trial: participant, group, session, set, trial, attempt,
///                     assistance, status, every metric and timing QC, the samples file
///   participants.csv  a row per participant (revealed group only; allocation rows never leave)
///   sessions.csv      a row per session with its setup
///   sub-<code>/ses-<n>/sub-<code>_ses-<n>_set-<s>_trial-<t>_att-<a>_samples.csv (and _device.csv)
///   data_dictionary.json  every column of every file with unit, type and meaning
/// RFC 4180 CSV (CRLF, header row), ISO 8601 UTC times, missing values empty.
/// A repeated session number gets `_run-<k>` (k ≥ 2) in its file names.
/// @throws std::invalid_argument for an unknown study or a non-empty directory; StorageError
/// when a file cannot be written.
ExportSummary ExportStudy(Database& database, std::int64_t study_id,
                          const std::filesystem::path& directory,
                          const ExportOptions& options = {});

}  // namespace hsc::storage
