#include "hsc/app/cli/station.hpp"

#include <chrono>
#include <iostream>

#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::app {

storage::Database OpenStation(const std::string& db_path, const std::string& program) {
  storage::OpenOptions options;
  options.program = program;
  options.create = false;
  storage::Database db = storage::Database::Open(db_path, options);
  // What the open recovered from an earlier writer that could not commit, and what it could
  // not: the operator reads it before anything else runs.
  const storage::RecoveryReport& recovery = db.recovery();
  for (const storage::RecoveredFile& file : recovery.files.imported) {
    std::cerr << "recovered " << file.samples_added << " samples and " << file.device_samples_added
              << " device samples of trial " << file.trial_id << " from " << file.file.string()
              << (file.outcome_applied ? " (with its end)" : "") << "\n";
  }
  for (const std::string& problem : recovery.problems) {
    std::cerr << "warning: database recovery: " << problem << "\n";
  }
  return db;
}

StudyContext LoadStudy(storage::Database& db, const std::string& study_code) {
  std::optional<storage::StudyRecord> study;
  if (study_code.empty()) {
    const std::vector<storage::StudyRecord> studies = db.ListStudies();
    if (studies.empty()) {
      throw CommandError("the station database has no study yet (run `hsc study create`)");
    }
    if (studies.size() > 1) {
      std::string codes;
      for (const auto& s : studies) codes += (codes.empty() ? "" : ", ") + s.code;
      throw CommandError("the station has several studies (" + codes + "): name one with --study");
    }
    study = studies.front();
  } else {
    study = db.FindStudy(study_code);
    if (!study) throw CommandError("no study with code '" + study_code + "' in this database");
  }
  StudyContext context;
  context.study = *study;
  context.protocol = protocols::ParseProtocol(study->protocol_json, "study " + study->code,
                                              protocols::ProtocolOrigin::kStoredStudy);
  return context;
}

std::pair<StudyContext, storage::ParticipantRecord> LoadParticipant(storage::Database& db,
                                                                    const std::string& code,
                                                                    const std::string& study_code) {
  if (!study_code.empty()) {
    StudyContext context = LoadStudy(db, study_code);
    auto participant = db.FindParticipant(context.study.id, code);
    if (!participant) {
      throw CommandError("no participant '" + code + "' in study '" + study_code + "'");
    }
    return {std::move(context), *participant};
  }
  std::optional<std::pair<StudyContext, storage::ParticipantRecord>> found;
  for (const storage::StudyRecord& study : db.ListStudies()) {
    auto participant = db.FindParticipant(study.id, code);
    if (!participant) continue;
    if (found) {
      throw CommandError("participant code '" + code +
                         "' exists in several studies: name one with --study");
    }
    found.emplace(LoadStudy(db, study.code), *participant);
  }
  if (!found) throw CommandError("no participant with code '" + code + "' in this database");
  return std::move(*found);
}

base::Date Today() {
  return std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
}

base::Date DateOf(storage::UtcTime time) {
  return std::chrono::floor<std::chrono::days>(time);
}

std::string AgeBand(int age_years) {
  if (age_years < 18) return "<18";
  if (age_years <= 29) return "18-29";
  if (age_years <= 39) return "30-39";
  if (age_years <= 50) return "40-50";
  return ">50";
}

}  // namespace hsc::app
