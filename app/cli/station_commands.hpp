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
