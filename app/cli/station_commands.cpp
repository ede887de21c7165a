#include "hsc/app/cli/station_commands.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "hsc/app/cli/station.hpp"
#include "hsc/base/utc_time.hpp"
#include "hsc/protocols/allocation.hpp"
#include "hsc/protocols/eligibility.hpp"
#include "hsc/protocols/protocol_loader.hpp"
#include "hsc/protocols/schedule.hpp"
#include "hsc/storage/bids_exporter.hpp"
#include "hsc/storage/exporter.hpp"

namespace hsc::app {
namespace {

std::string ReadFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CommandError(std::string("cannot read the ") + what + " file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

protocols::Hand ParseHand(const std::string& text) {
  if (text == "right") return protocols::Hand::kRight;
  if (text == "left") return protocols::Hand::kLeft;
  throw CommandError("--handedness '" + text + "': expected 'right' or 'left'");
}

}  // namespace

int RunInit(const std::string& db_path, std::ostream& out) {
  storage::OpenOptions options;
  options.program = "hsc init";
  storage::Database db = storage::Database::Open(db_path, options);
  out << "station database ready: " << db.path().string() << " (schema version "
      << db.schema_version() << ")\n";
  return 0;
}

int RunAllocationGenerate(const AllocationOptions& options, std::ostream& out) {
  const protocols::Protocol protocol = protocols::LoadProtocolFile(options.protocol_path);
  if (options.out_path.empty()) throw CommandError("--out: a file path is required");
  if (std::filesystem::exists(options.out_path) && !options.overwrite) {
    throw CommandError("--out '" + options.out_path +
                       "' exists; an allocation table is never overwritten (remove it first)");
  }
  const protocols::AllocationTableData table =
      protocols::GenerateAllocationTable(protocol, options.seed, options.size, options.block_sizes);
  const std::string csv = protocols::WriteAllocationCsv(table);
  {
    std::ofstream file(options.out_path, std::ios::binary | std::ios::trunc);
    if (!file) throw CommandError("cannot write '" + options.out_path + "'");
    file << csv;
    if (!file.flush()) throw CommandError("writing '" + options.out_path + "' failed");
  }
  out << "allocation table for protocol '" << protocol.id << "': " << table.rows.size()
      << " rows over " << protocols::Strata(protocol).size() << " strata written to "
      << options.out_path << "\nsha256 " << protocols::AllocationTableSha256(table)
      << "\nKeep the seed with the statistician: it is not in the table and never goes into "
         "the station database.\n";
  return 0;
}

int RunStudyCreate(const StudyCreateOptions& options, std::ostream& out) {
  // Everything is checked before anything is written.
  const std::string protocol_text = ReadFile(options.protocol_path, "protocol");
  const protocols::Protocol protocol =
      protocols::ParseProtocol(protocol_text, options.protocol_path);
  const std::string csv = ReadFile(options.allocation_path, "allocation table");
  const protocols::AllocationTableData table =
      protocols::ReadAllocationCsv(protocol, csv, options.allocation_path);
  storage::Database db = OpenStation(options.db_path, "hsc study create");
  const std::string code = options.code.empty() ? protocol.id : options.code;
  if (db.FindStudy(code)) throw CommandError("a study with code '" + code + "' already exists");
  std::vector<storage::AllocationRow> rows;
  rows.reserve(table.rows.size());
  for (const protocols::AllocationRow& row : table.rows) {
    rows.push_back({row.stratum, row.position, row.group_id});
  }
  storage::StudyRecord study;
  study.code = code;
  study.title = protocol.name;
  study.protocol_json = protocol_text;
  const storage::Actor actor{"operator:" + options.operator_name, "study creation"};
  const storage::StudyRecord created = db.CreateStudy(study, actor);
  db.ImportAllocationTable(created.id, rows, protocols::AllocationTableSha256(table), actor);
  out << "study '" << created.code << "' created from " << options.protocol_path << " (protocol "
      << protocol.id << " " << protocol.version << ", sha256 " << created.protocol_sha256
      << "); allocation table imported (" << rows.size() << " concealed rows)\n";
  return 0;
}

int RunEnroll(const EnrollOptions& options, std::ostream& out) {
  storage::Database db = OpenStation(options.db_path, "hsc enroll");
  const StudyContext context = LoadStudy(db, options.study);
  const protocols::Protocol& protocol = context.protocol;
  const base::Date today = options.now ? DateOf(*options.now) : Today();
  protocols::Screening screening;
  screening.age_years = options.age;
  screening.dominant_hand = ParseHand(options.handedness);
  screening.upper_limb_impairment = options.upper_limb_impairment;
  screening.cognitive_impairment = options.cognitive_impairment;
  std::vector<protocols::FailedCriterion> failed =
      protocols::CheckEligibility(protocol.eligibility, screening);
  protocols::Consent consent;
  consent.form_version = options.consent_version;
  consent.date = options.consent_date.empty() ? today : base::ParseDate(options.consent_date);
  const auto consent_problems = protocols::CheckConsent(protocol, consent, today);
  failed.insert(failed.end(), consent_problems.begin(), consent_problems.end());
  if (!failed.empty()) {
    std::string reasons;
    for (const auto& f : failed) reasons += "\n  - " + f.criterion + ": " + f.reason;
    throw CommandError("'" + options.code +
                       "' cannot be enrolled; nothing was allocated:" + reasons);
  }
  if (db.FindParticipant(context.study.id, options.code)) {
    throw CommandError("participant '" + options.code + "' is already enrolled in study '" +
                       context.study.code + "'");
  }
  storage::ParticipantRecord participant;
  participant.study_id = context.study.id;
  participant.code = options.code;
  participant.sex = options.sex;
  participant.age_band = AgeBand(options.age);
  participant.handedness = options.handedness;
  participant.stratum = protocols::StratumKey(protocol, options.strata);
  participant.consent_version = options.consent_version;
  participant.consent_at = std::chrono::time_point_cast<std::chrono::milliseconds>(
      std::chrono::sys_time<std::chrono::milliseconds>(*consent.date));
  if (options.synthetic_skill >= 0.0) participant.synthetic_skill = options.synthetic_skill;
  if (options.now) participant.enrolled_at = *options.now;
  const storage::ParticipantRecord stored = db.EnrolParticipant(
      participant, {"operator:" + options.operator_name, "enrolment of an eligible participant"});
  out << "enrolled '" << stored.code << "' in study '" << context.study.code << "' (stratum "
      << stored.stratum << ")";
  if (protocol.unblind_operator) {
    out << ": group " << stored.group_code;
  } else {
    out << ": allocated; the group stays concealed from the operator";
  }
  out << "\n";
  return 0;
}

int RunWithdraw(const std::string& db_path, const std::string& study, const std::string& code,
                const std::string& reason, const std::string& operator_name, std::ostream& out) {
  if (reason.empty()) throw CommandError("--reason: a withdrawal needs a reason");
  storage::Database db = OpenStation(db_path, "hsc withdraw");
  const auto [context, participant] = LoadParticipant(db, code, study);
  db.WithdrawParticipant(participant.id, base::NowUtc(), reason,
                         {"operator:" + operator_name, reason});
  out << "'" << code << "' withdrawn from study '" << context.study.code
      << "': no further sessions; kept data stays\n";
  return 0;
}

std::vector<ScheduleEntry> ListSchedule(storage::Database& db, base::Date day) {
  std::vector<ScheduleEntry> entries;
  for (const storage::StudyRecord& study : db.ListStudies()) {
    const StudyContext context = LoadStudy(db, study.code);
    for (const storage::ParticipantRecord& p : db.ListParticipants(study.id)) {
      if (p.withdrawn_at) continue;
      const protocols::ParticipantSchedule schedule =
          protocols::BuildSchedule(context.protocol, p.group_code);
      const std::vector<int> done = db.CompletedSessionNumbers(p.id);
      int next = 1;
      while (std::find(done.begin(), done.end(), next) != done.end()) ++next;
      if (next > static_cast<int>(schedule.sessions.size())) continue;
      std::optional<base::Date> first;
      bool interrupted = false;
      for (const storage::SessionRecord& s : db.ListSessions(p.id)) {
        if (s.session_number == 1 && (!first || DateOf(s.started_at) < *first)) {
          first = DateOf(s.started_at);
        }
        interrupted = interrupted || s.session_number == next;
      }
      const auto window = protocols::SessionWindow(schedule, next, DateOf(p.enrolled_at), first);
      if (!window) continue;
      ScheduleEntry entry;
      entry.study_code = study.code;
      entry.participant_code = p.code;
      entry.session_number = next;
      entry.session_count = static_cast<int>(schedule.sessions.size());
      entry.window = *window;
      entry.interrupted = interrupted;
      entry.status = day < window->earliest                    ? DueStatus::kNotYet
                     : window->latest && day > *window->latest ? DueStatus::kOverdue
                                                               : DueStatus::kDue;
      entries.push_back(entry);
    }
  }
  return entries;
}

int RunSchedule(const std::string& db_path, const std::string& date, std::ostream& out) {
  storage::Database db = OpenStation(db_path, "hsc schedule");
  const base::Date day = date.empty() ? Today() : base::ParseDate(date);
  out << "due on " << base::FormatDate(day) << ":\n";
  int due = 0;
  for (const ScheduleEntry& entry : ListSchedule(db, day)) {
    if (entry.status == DueStatus::kNotYet) continue;
    ++due;
    const protocols::DueWindow& window = entry.window;
    out << "  " << entry.study_code << "  " << entry.participant_code << "  session "
        << entry.session_number << "  window " << base::FormatDate(window.earliest) << " .. "
        << (window.latest ? base::FormatDate(*window.latest) : std::string("open"))
        << (entry.status == DueStatus::kOverdue ? "  OVERDUE" : "") << "\n";
  }
  if (due == 0) out << "  nobody\n";
  return 0;
}

int RunNote(const std::string& db_path, const std::string& study, const std::string& code,
            const std::string& text, const std::string& operator_name, std::ostream& out) {
  if (text.empty()) throw CommandError("a note needs text");
  storage::Database db = OpenStation(db_path, "hsc note");
  const auto [context, participant] = LoadParticipant(db, code, study);
  storage::AuditEvent event;
  event.who = "operator:" + operator_name;
  event.what = "note";
  event.why = text;
  event.study_id = context.study.id;
  event.participant_id = participant.id;
  const std::vector<storage::SessionRecord> sessions = db.ListSessions(participant.id);
  if (!sessions.empty()) event.session_id = sessions.back().id;
  db.AppendEvent(event);
  out << "note added for '" << code << "'\n";
  return 0;
}

namespace {

std::vector<storage::StudyRecord> StudiesToExport(storage::Database& db, const std::string& study) {
  std::vector<storage::StudyRecord> studies;
  if (study.empty()) {
    studies = db.ListStudies();
  } else {
    studies.push_back(LoadStudy(db, study).study);
  }
  if (studies.empty()) throw CommandError("the station database has no study to export");
  return studies;
}

}  // namespace

int RunExport(const std::string& db_path, const std::string& study, const std::string& out_dir,
              bool device_samples, const std::string& operator_name, std::ostream& out) {
  storage::Database db = OpenStation(db_path, "hsc export");
  const std::vector<storage::StudyRecord> studies = StudiesToExport(db, study);
  for (const storage::StudyRecord& s : studies) {
    const std::filesystem::path dir = studies.size() == 1 ? std::filesystem::path(out_dir)
                                                          : std::filesystem::path(out_dir) / s.code;
    storage::ExportOptions options;
    options.device_samples = device_samples;
    options.actor = {"operator:" + operator_name, "export for analysis"};
    const storage::ExportSummary summary = storage::ExportStudy(db, s.id, dir, options);
    out << "study '" << s.code << "' exported to " << dir.string() << ": " << summary.participants
        << " participants, " << summary.sessions << " sessions, " << summary.trials << " trials, "
        << summary.samples << " samples, " << summary.files << " files, " << summary.bytes / 1024
        << " KiB\n";
  }
  return 0;
}

int RunBidsExport(const std::string& db_path, const std::string& study, const std::string& out_dir,
                  bool device_samples, const std::vector<std::string>& authors,
                  const std::string& operator_name, std::ostream& out) {
  storage::Database db = OpenStation(db_path, "hsc export");
  const std::vector<storage::StudyRecord> studies = StudiesToExport(db, study);
  for (const storage::StudyRecord& s : studies) {
    const std::filesystem::path dir = studies.size() == 1 ? std::filesystem::path(out_dir)
                                                          : std::filesystem::path(out_dir) / s.code;
    storage::BidsExportOptions options;
    options.device_samples = device_samples;
    options.authors = authors;
    options.actor = {"operator:" + operator_name, "BIDS export for sharing"};
    const storage::BidsExportSummary summary = storage::ExportBids(db, s.id, dir, options);
    out << "study '" << s.code << "' exported as BIDS to " << dir.string() << ": "
        << summary.subjects << " subjects, " << summary.sessions << " sessions, " << summary.runs
        << " runs, " << summary.samples << " samples, " << summary.device_samples
        << " device samples, " << summary.events << " events, " << summary.files << " files, "
        << summary.bytes / 1024 << " KiB";
    if (summary.trials_without_samples > 0) {
      out << " (" << summary.trials_without_samples
          << " trial attempts without samples have no run)";
    }
    out << "\n";
  }
  return 0;
}

}  // namespace hsc::app
