#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <utility>

#include "hsc/base/sha256.hpp"
#include "hsc/base/utc_time.hpp"
#include "hsc/storage/audit_log.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/detail/database_rows.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"

// Studies, their allocation table, and participants: enrolment (which reveals one allocation
// row), withdrawal and reads.

namespace hsc::storage {

using detail::BindInOrder;
using detail::Event;
using detail::ReadInOrder;
using detail::RequireJsonObject;

namespace {

constexpr const char* kParticipantColumns =
    "participant_id, study_id, code, sex, age_band, handedness, stratum, group_code, "
    "consent_version, consent_at, withdrawn_at, withdrawal_reason, synthetic_skill, enrolled_at";
constexpr const char* kStudyColumns =
    "study_id, code, title, protocol_json, protocol_sha256, coalesce(allocation_sha256, ''), "
    "created_at";

// In the order of kParticipantColumns.
ParticipantRecord ReadParticipant(const Statement& s) {
  ParticipantRecord p;
  ReadInOrder(s, p.id, p.study_id, p.code, p.sex, p.age_band, p.handedness, p.stratum, p.group_code,
              p.consent_version, p.consent_at, p.withdrawn_at, p.withdrawal_reason,
              p.synthetic_skill, p.enrolled_at);
  return p;
}

// In the order of kStudyColumns.
StudyRecord ReadStudy(const Statement& s) {
  StudyRecord r;
  ReadInOrder(s, r.id, r.code, r.title, r.protocol_json, r.protocol_sha256, r.allocation_sha256,
              r.created_at);
  return r;
}

void RequireCode(const std::string& code, const std::string& what) {
  const bool ok =
      !code.empty() && code.size() <= 64 && std::all_of(code.begin(), code.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               c == '-' || c == '_';
      });
  if (!ok) {
    throw std::invalid_argument(what + " \"" + code +
                                "\" is invalid; expected 1 to 64 letters, digits, '-' or '_'");
  }
}

}  // namespace

// --- studies ---------------------------------------------------------------------------------

StudyRecord Database::CreateStudy(const StudyRecord& study, const Actor& actor) {
  RequireCode(study.code, "study code");
  RequireJsonObject(study.protocol_json, "study " + study.code + " protocol");
  StudyRecord stored = study;
  stored.protocol_sha256 = base::Sha256Hex(study.protocol_json);
  stored.allocation_sha256.clear();
  stored.created_at = study.created_at == UtcTime{} ? base::NowUtc() : study.created_at;
  Connection& c = *connection_;
  Transaction transaction(c);
  {
    Statement exists(c, "SELECT count(*) FROM studies WHERE code = ?");
    exists.Bind(1, study.code);
    exists.Step();
    if (exists.Int(0) != 0) {
      throw StorageError("database " + path_.string() + ": a study with code \"" + study.code +
                         "\" exists already; expected a new code");
    }
  }
  Statement insert(c,
                   "INSERT INTO studies (code, title, protocol_json, protocol_sha256, created_at) "
                   "VALUES (?, ?, ?, ?, ?)");
  BindInOrder(insert, stored.code, stored.title, stored.protocol_json, stored.protocol_sha256,
              stored.created_at);
  insert.Run();
  stored.id = c.LastInsertId();
  AuditEvent e = Event(actor, "study creation");
  e.at = stored.created_at;
  e.study_id = stored.id;
  e.details_json =
      nlohmann::json{{"code", stored.code}, {"protocol_sha256", stored.protocol_sha256}}.dump();
  storage::AppendEvent(c, e);
  transaction.Commit();
  return stored;
}

std::vector<StudyRecord> Database::ListStudies() {
  Statement s(*connection_,
              std::string("SELECT ") + kStudyColumns + " FROM studies ORDER BY study_id");
  std::vector<StudyRecord> studies;
  while (s.Step()) studies.push_back(ReadStudy(s));
  return studies;
}

std::optional<StudyRecord> Database::FindStudy(const std::string& code) {
  Statement s(*connection_,
              std::string("SELECT ") + kStudyColumns + " FROM studies WHERE code = ?");
  s.Bind(1, code);
  if (!s.Step()) return std::nullopt;
  return ReadStudy(s);
}

void Database::ImportAllocationTable(std::int64_t study_id, std::span<const AllocationRow> rows,
                                     const std::string& table_sha256, const Actor& actor) {
  if (rows.empty())
    throw std::invalid_argument("allocation table for study " + std::to_string(study_id) +
                                " is empty; expected rows");
  if (table_sha256.size() != 64) {
    throw std::invalid_argument("allocation table hash \"" + table_sha256 +
                                "\" is not a SHA-256 hex digest (64 hex digits)");
  }
  std::set<std::pair<std::string, std::int64_t>> seen;
  for (const AllocationRow& row : rows) {
    if (row.stratum.empty() || row.group_code.empty() || row.sequence < 1) {
      throw std::invalid_argument(
          "allocation row (stratum \"" + row.stratum + "\", sequence " +
          std::to_string(row.sequence) + ", group \"" + row.group_code +
          "\") is incomplete; expected a stratum, a sequence ≥ 1 and a group");
    }
    if (!seen.emplace(row.stratum, row.sequence).second) {
      throw std::invalid_argument("allocation table repeats stratum \"" + row.stratum +
                                  "\" sequence " + std::to_string(row.sequence));
    }
  }
  Connection& c = *connection_;
  Transaction transaction(c);
  {
    Statement study(c, "SELECT allocation_sha256 FROM studies WHERE study_id = ?");
    study.Bind(1, study_id);
    if (!study.Step())
      throw std::invalid_argument("study " + std::to_string(study_id) + " does not exist");
    if (!study.IsNull(0)) {
      throw std::invalid_argument("study " + std::to_string(study_id) +
                                  " already has an allocation table (sha256 " + study.Text(0) +
                                  "); a table is imported once");
    }
  }
  Statement insert(c,
                   "INSERT INTO allocations (study_id, stratum, sequence, group_code) "
                   "VALUES (?, ?, ?, ?)");
  for (const AllocationRow& row : rows) {
    BindInOrder(insert, study_id, row.stratum, row.sequence, row.group_code);
    insert.Run();
  }
  Statement update(c, "UPDATE studies SET allocation_sha256 = ? WHERE study_id = ?");
  BindInOrder(update, table_sha256, study_id);
  update.Run();
  AuditEvent e = Event(actor, "allocation import");
  e.study_id = study_id;
  e.details_json = nlohmann::json{{"rows", rows.size()}, {"sha256", table_sha256}}.dump();
  storage::AppendEvent(c, e);
  transaction.Commit();
}

// --- participants ----------------------------------------------------------------------------

ParticipantRecord Database::EnrolParticipant(const ParticipantRecord& participant,
                                             const Actor& actor) {
  RequireCode(participant.code, "participant code");
  if (participant.consent_version.empty()) {
    throw std::invalid_argument("participant " + participant.code +
                                " has no consent version; expected the signed form's version");
  }
  if (participant.stratum.empty()) {
    throw std::invalid_argument("participant " + participant.code + " has no stratum");
  }
  if (participant.synthetic_skill &&
      !(*participant.synthetic_skill >= 0.0 && *participant.synthetic_skill <= 1.0)) {
    throw std::invalid_argument("participant " + participant.code + " synthetic_skill " +
                                std::to_string(*participant.synthetic_skill) +
                                " is outside [0, 1]");
  }
  Connection& c = *connection_;
  Transaction transaction(c);
  {
    Statement used(c, "SELECT count(*) FROM participants WHERE study_id = ? AND code = ?");
    used.Bind(1, participant.study_id).Bind(2, participant.code);
    used.Step();
    if (used.Int(0) != 0) {
      throw std::invalid_argument("participant code \"" + participant.code +
                                  "\" is already enrolled in study " +
                                  std::to_string(participant.study_id));
    }
  }
  // The one row this enrolment may see: the lowest unrevealed sequence of the stratum.
  Statement next(c,
                 "SELECT sequence, group_code FROM allocations WHERE study_id = ? AND stratum = ? "
                 "AND participant_id IS NULL ORDER BY sequence LIMIT 1");
  next.Bind(1, participant.study_id).Bind(2, participant.stratum);
  if (!next.Step()) {
    throw StorageError("study " + std::to_string(participant.study_id) +
                       " has no unrevealed allocation left for stratum \"" + participant.stratum +
                       "\" (no table imported, or the stratum is exhausted)");
  }
  AllocationReveal reveal{participant.stratum, next.Int(0), next.Text(1), base::NowUtc()};
  next.Reset();

  ParticipantRecord stored = participant;
  stored.group_code = reveal.group_code;
  stored.enrolled_at =
      participant.enrolled_at == UtcTime{} ? reveal.revealed_at : participant.enrolled_at;
  if (stored.consent_at == UtcTime{}) stored.consent_at = stored.enrolled_at;
  stored.withdrawn_at.reset();
  stored.withdrawal_reason.clear();
  Statement insert(c,
                   "INSERT INTO participants (study_id, code, sex, age_band, handedness, stratum, "
                   "group_code, consent_version, consent_at, synthetic_skill, enrolled_at) "
                   "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  BindInOrder(insert, stored.study_id, stored.code, stored.sex, stored.age_band, stored.handedness,
              stored.stratum, stored.group_code, stored.consent_version, stored.consent_at,
              stored.synthetic_skill, stored.enrolled_at);
  insert.Run();
  stored.id = c.LastInsertId();
  Statement mark(c,
                 "UPDATE allocations SET participant_id = ?, revealed_at = ? WHERE study_id = ? "
                 "AND stratum = ? AND sequence = ? AND participant_id IS NULL");
  BindInOrder(mark, stored.id, reveal.revealed_at, stored.study_id, reveal.stratum,
              reveal.sequence);
  mark.Run();

  // The enrolment, the consent and the reveal: three events about the new participant.
  const auto audit = [&](const char* what, UtcTime at, const nlohmann::json& details) {
    AuditEvent e = Event(actor, what);
    e.at = at;
    e.study_id = stored.study_id;
    e.participant_id = stored.id;
    e.details_json = details.dump();
    storage::AppendEvent(c, e);
  };
  audit("enrolment", stored.enrolled_at,
        nlohmann::json{{"code", stored.code}, {"stratum", stored.stratum}});
  audit("consent", stored.consent_at, nlohmann::json{{"version", stored.consent_version}});
  audit("allocation reveal", reveal.revealed_at,
        nlohmann::json{{"stratum", reveal.stratum},
                       {"sequence", reveal.sequence},
                       {"group", reveal.group_code}});
  transaction.Commit();
  return stored;
}

void Database::WithdrawParticipant(std::int64_t participant_id, UtcTime when,
                                   const std::string& reason, const Actor& actor) {
  if (reason.empty()) {
    throw std::invalid_argument("withdrawal of participant " + std::to_string(participant_id) +
                                " has no reason; expected one (e.g. \"participant's wish\")");
  }
  Connection& c = *connection_;
  Transaction transaction(c);
  Statement update(c,
                   "UPDATE participants SET withdrawn_at = ?, withdrawal_reason = ? "
                   "WHERE participant_id = ? AND withdrawn_at IS NULL");
  const UtcTime at = when == UtcTime{} ? base::NowUtc() : when;
  BindInOrder(update, at, reason, participant_id);
  update.Run();
  if (c.Changes() != 1) {
    throw StorageError("participant " + std::to_string(participant_id) +
                       " is unknown or already withdrawn");
  }
  AuditEvent e = Event(actor, "withdrawal");
  e.at = at;
  e.why = reason;
  e.participant_id = participant_id;
  storage::AppendEvent(c, e);
  transaction.Commit();
}

std::vector<ParticipantRecord> Database::ListParticipants(std::int64_t study_id) {
  Statement s(*connection_, std::string("SELECT ") + kParticipantColumns +
                                " FROM participants WHERE study_id = ? ORDER BY participant_id");
  s.Bind(1, study_id);
  std::vector<ParticipantRecord> participants;
  while (s.Step()) participants.push_back(ReadParticipant(s));
  return participants;
}

std::optional<ParticipantRecord> Database::FindParticipant(std::int64_t study_id,
                                                           const std::string& code) {
  Statement s(*connection_, std::string("SELECT ") + kParticipantColumns +
                                " FROM participants WHERE study_id = ? AND code = ?");
  s.Bind(1, study_id).Bind(2, code);
  if (!s.Step()) return std::nullopt;
  return ReadParticipant(s);
}

}  // namespace hsc::storage
