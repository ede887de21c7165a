#pragma once

// The clinic's day outside the robot: station database, the statistician's allocation table,
// studies, enrolment, withdrawal, the schedule, notes and the export. Each returns the exit
// code and writes what a person reads to `out`; bad input throws CommandError (or the
// library's own exception) with a message naming what was wrong.

#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "hsc/base/utc_time.hpp"
#include "hsc/protocols/schedule.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/records.hpp"

namespace hsc::app {

int RunInit(const std::string& db_path, std::ostream& out);

struct AllocationOptions {
  std::string protocol_path;
  std::uint64_t seed = 0;
  int size = 0;  ///< Rows per stratum (at least; whole blocks).
  std::vector<int> block_sizes;
  std::string out_path;
  bool overwrite = false;
};
int RunAllocationGenerate(const AllocationOptions& options, std::ostream& out);

struct StudyCreateOptions {
  std::string db_path;
  std::string protocol_path;
  std::string allocation_path;
  std::string code;  ///< Empty: the protocol's id.
  std::string operator_name = "operator";
};
int RunStudyCreate(const StudyCreateOptions& options, std::ostream& out);

struct EnrollOptions {
  std::string db_path;
  std::string study;
  std::string code;
  std::string sex;
  int age = 0;
  std::string handedness;
  std::string consent_version;
  std::string consent_date;  ///< YYYY-MM-DD; empty: today.
  bool upper_limb_impairment = false;
  bool cognitive_impairment = false;
  std::map<std::string, std::string> strata;  ///< factor → level.
  std::string operator_name = "operator";
  double synthetic_skill = -1.0;  ///< ≥ 0 marks a simulated participant.
  /// Simulated studies: the enrolment's date and time instead of the wall clock's (consent is
  /// checked against its date and the participant is enrolled then).
  std::optional<storage::UtcTime> now;
};
int RunEnroll(const EnrollOptions& options, std::ostream& out);

int RunWithdraw(const std::string& db_path, const std::string& study, const std::string& code,
                const std::string& reason, const std::string& operator_name, std::ostream& out);

/// Where a participant's next session stands on a day (`hsc schedule`, the station's Today).
enum class DueStatus {
  kDue,      ///< The day is inside the session's window.
  kOverdue,  ///< The window closed before the day: the session was missed (it runs only forced).
  kNotYet,   ///< The window opens after the day.
};

/// A participant's next session: the one after their last complete session.
struct ScheduleEntry {
  std::string study_code;
  std::string participant_code;
  int session_number = 1;
  int session_count = 1;
  protocols::DueWindow window;
  DueStatus status = DueStatus::kDue;
  /// An earlier attempt at this session was interrupted: it continues with `session resume`.
  bool interrupted = false;
};

/// Every enrolled participant who has not withdrawn and has a session left whose window is
/// known, study by study in enrolment order.
std::vector<ScheduleEntry> ListSchedule(storage::Database& db, base::Date day);

/// Prints the entries of `ListSchedule` that are due or overdue on `date` (empty: today).
int RunSchedule(const std::string& db_path, const std::string& date, std::ostream& out);

int RunNote(const std::string& db_path, const std::string& study, const std::string& code,
            const std::string& text, const std::string& operator_name, std::ostream& out);

int RunExport(const std::string& db_path, const std::string& study, const std::string& out_dir,
              bool device_samples, const std::string& operator_name, std::ostream& out);

/// `hsc export --bids`: each study as a BIDS motion dataset (storage/bids_exporter.hpp) in
/// `out_dir`, or in `out_dir/<code>` when the station holds more than one and none is named.
int RunBidsExport(const std::string& db_path, const std::string& study, const std::string& out_dir,
                  bool device_samples, const std::vector<std::string>& authors,
                  const std::string& operator_name, std::ostream& out);

}  // namespace hsc::app
