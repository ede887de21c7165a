#pragma once

// Shared pieces of the station commands: the study and participant lookups every command
// needs, with clear errors naming what was not found.

#include <optional>
#include <string>
#include <utility>

#include "hsc/base/utc_time.hpp"
#include "hsc/protocols/protocol.hpp"
#include "hsc/storage/database.hpp"

namespace hsc::app {

/// A user-facing error: main() prints it and exits non-zero.
class CommandError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StudyContext {
  storage::StudyRecord study;
  protocols::Protocol protocol;
};

/// Opens an existing station database (never creates one here).
storage::Database OpenStation(const std::string& db_path, const std::string& program);

/// The study with this code; with an empty code, the station's only study.
StudyContext LoadStudy(storage::Database& db, const std::string& study_code);

/// The participant with this code in the given study (or in the station's only study holding
/// that code).
std::pair<StudyContext, storage::ParticipantRecord> LoadParticipant(storage::Database& db,
                                                                    const std::string& code,
                                                                    const std::string& study_code);

base::Date Today();
base::Date DateOf(storage::UtcTime time);
/// The age band stored instead of the age ("18-29", "30-39", "40-50", or "<18", ">50").
std::string AgeBand(int age_years);

}  // namespace hsc::app
