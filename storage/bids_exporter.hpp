#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hsc/storage/records.hpp"

namespace hsc::storage {

class Database;

/// The BIDS version the dataset declares (dataset_description.json) and the task label of every
/// run.
inline constexpr std::string_view kBidsVersion = "1.9.0";
inline constexpr std::string_view kBidsTask = "cartpendulum";

/// One channel of a BIDS motion tracking system: a column of `_motion.tsv`, a row of
/// `_channels.tsv`. Name, units and description come from the record's field table
/// (record_fields.hpp); type, component and tracked point are the motion datatype's (BIDS 1.9,
/// "Motion"), given once per field in bids_exporter.cpp.
struct BidsChannel {
  std::string name;
  std::string component;      ///< x, or n/a for a scalar
  std::string type;           ///< LATENCY, POS, VEL, ACCEL, JNTANG, GYRO, MISC
  std::string tracked_point;  ///< cart, pendulum, handle, or n/a
  std::string units;          ///< SI, n/a when dimensionless or a code
  std::string description;
};

/// The channels of the filter-tick samples (tracking system `filter`, kSampleFields) and of the
/// 1 kHz device samples (tracking system `device`, kDeviceSampleFields), in column order.
const std::vector<BidsChannel>& BidsFilterChannels();
const std::vector<BidsChannel>& BidsDeviceChannels();

/// A participant's code as a BIDS label (letters and digits only): the code without its '-'
/// and '_'. Two codes of a study that give the same label are refused by ExportBids.
std::string BidsLabel(std::string_view code);

struct BidsExportOptions {
  bool device_samples = false;  ///< also write the `tracksys-device` run of each trial (1 kHz)
  /// dataset_description.json's Authors; the station does not record them, and without any
  /// the validator warns (NO_AUTHORS).
  std::vector<std::string> authors = {};
  Actor actor = {};  ///< who exported (audited as "export")
};

struct BidsExportSummary {
  std::int64_t subjects = 0;
  std::int64_t sessions = 0;
  std::int64_t runs = 0;                    ///< trial attempts exported, one run each
  std::int64_t trials_without_samples = 0;  ///< attempts with no stored sample: no run
  std::int64_t samples = 0;
  std::int64_t device_samples = 0;
  std::int64_t events = 0;
  std::int64_t files = 0;
  std::uintmax_t bytes = 0;
};

/// Exports one study as a BIDS 1.9 dataset of the motion datatype into `directory` (created; it
/// must not exist or be empty): dataset_description.json, README, CHANGES, participants.tsv and
/// .json, task-cartpendulum_events.json, and per subject `sub-<label>_sessions.tsv`, per
/// session `sub-<label>_ses-<n>_scans.tsv`, and per trial attempt a run in `motion/`: for the
/// filter ticks (`tracksys-filter`) and, with `device_samples`, the 1 kHz device samples
/// (`tracksys-device`), each `_motion.tsv`, `_motion.json` and `_channels.tsv`; and the run's
/// `_events.tsv` (the trial, the swing-up, every rejection). storage/README.md, "BIDS export",
/// has the layout and its choices.
/// @throws std::invalid_argument for an unknown study, a non-empty directory or two codes with
/// one label; StorageError when a file cannot be written.
BidsExportSummary ExportBids(Database& database, std::int64_t study_id,
                             const std::filesystem::path& directory,
                             const BidsExportOptions& options = {});

}  // namespace hsc::storage
