#pragma once

// Small MIG and OCIP studies for the statistics tests, generated deterministically (a fixed
// seed, no library distribution whose output could change) and written into a real station
// database through storage's own API, so the report reads them as it reads a clinic's data and
// `hsc export` writes them as it writes a clinic's. Each has what the report must handle: an
// aborted attempt repeated (the repeat counts), a trial aborted and never repeated (its block is
// incomplete, so its participant leaves the ANOVA), groups of unequal size, and (OCIP) a trial
// beyond the last block of five.

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "hsc/base/sha256.hpp"
#include "hsc/storage/database.hpp"

namespace hsc::app::science::test {

struct PlannedTrial {
  int session = 1;
  int set = 1;
  int trial = 1;
  std::string assistance = "none";
  std::string shadow;           ///< empty: no shadow criterion
  bool aborted_first = false;   ///< an aborted attempt 1 before the complete attempt 2
  bool never_complete = false;  ///< only an aborted attempt
};

struct PlannedParticipant {
  std::string code;
  std::string group;
  double skill = 0.5;
  std::vector<PlannedTrial> trials;
};

// Uniform in [0, 1) from the generator's raw bits (portable, unlike std distributions).
inline double Uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// A trial's metrics from the participant's skill, the trial's place in the study (practice) and
// its assistance, with noise.
inline core::TrialMetrics MetricsOf(std::mt19937_64& rng, double skill, int practice, bool assisted,
                                    bool has_shadow) {
  auto noise = [&] { return Uniform(rng) + Uniform(rng) + Uniform(rng) - 1.5; };
  core::TrialMetrics m;
  const double p = static_cast<double>(practice);
  m.balance_time_s =
      std::max(0.0, 1.5 + 4.0 * skill + 0.04 * p + (assisted ? 1.0 : 0.0) + 1.5 * noise());
  m.success = m.balance_time_s > 2.5;
  m.time_to_success_s = std::clamp(24.0 - 8.0 * skill - 0.1 * p + 4.0 * noise(), 1.0, 30.0);
  m.rms_error = 0.66 - 0.05 * skill - 0.001 * p + 0.02 * noise();
  m.ergodic_metric = 0.72 - 0.1 * skill - 0.003 * p + 0.05 * noise();
  if (assisted) {
    m.actions = 900;
    m.pra = std::clamp(0.35 - 0.25 * skill + 0.05 * noise(), 0.01, 0.9);
    m.rejected_actions = static_cast<int>(*m.pra * 900.0);
  }
  if (has_shadow) {
    m.shadow_pra = std::clamp(0.4 - 0.2 * skill + 0.05 * noise(), 0.01, 0.9);
    m.shadow_rejected_actions = static_cast<int>(*m.shadow_pra * 900.0);
  }
  return m;
}

/// Writes the participants into a new study `code` of the database under the shipped protocol
/// `protocol` (e.g. "mig-study"), in the order given (their groups revealed from an allocation
/// table in that order), one session per session number.
inline void WriteStudy(storage::Database& db, const std::string& code, const std::string& protocol,
                       const std::vector<PlannedParticipant>& people, std::uint64_t seed) {
  storage::StudyRecord study;
  study.code = code;
  study.title = code;
  std::ifstream in(std::string(HSC_SOURCE_DIR) + "/assets/protocols/" + protocol + ".json");
  study.protocol_json.assign(std::istreambuf_iterator<char>(in), {});
  const storage::StudyRecord stored = db.CreateStudy(study, {"test", "set-up"});
  std::vector<storage::AllocationRow> rows;
  std::string table;
  for (std::size_t i = 0; i < people.size(); ++i) {
    rows.push_back({"all", static_cast<std::int64_t>(i + 1), people[i].group});
    table += "all," + std::to_string(i + 1) + "," + people[i].group + "\n";
  }
  db.ImportAllocationTable(stored.id, rows, base::Sha256Hex(table), {"statistician", "import"});
  std::mt19937_64 rng(seed);
  for (const PlannedParticipant& planned : people) {
    storage::ParticipantRecord p;
    p.study_id = stored.id;
    p.code = planned.code;
    p.sex = "F";
    p.age_band = "18-29";
    p.handedness = "right";
    p.stratum = "all";
    p.consent_version = "v1";
    p.synthetic_skill = planned.skill;
    const storage::ParticipantRecord enrolled =
        db.EnrolParticipant(p, {"operator:test", "eligible"});
    std::optional<storage::SessionRecord> session;
    int practice = 0;
    for (const PlannedTrial& t : planned.trials) {
      if (!session || session->session_number != t.session) {
        if (session)
          db.EndSession(session->id, storage::SessionStatus::kComplete, "", {"test", ""});
        storage::SessionRecord s;
        s.participant_id = enrolled.id;
        s.session_number = t.session;
        s.operator_name = "operator:test";
        s.station = "station-1";
        s.software_version = "test";
        session = db.StartSession(s, {"operator:test", "scheduled"});
      }
      storage::TrialRecord record;
      record.session_id = session->id;
      record.set_number = t.set;
      record.trial_number = t.trial;
      record.assistance = t.assistance;
      record.shadow_criterion = t.shadow;
      const bool assisted = t.assistance != "none";
      if (t.aborted_first || t.never_complete) {
        record.attempt = 1;
        const std::int64_t id = db.BeginTrial(record);
        storage::TrialOutcome aborted;
        aborted.status = core::TrialStatus::kAborted;
        aborted.reason = "paused by the operator";
        aborted.actor = {"operator:test", ""};
        db.EndTrial(id, aborted);
        if (t.never_complete) continue;
        record.attempt = 2;
      }
      const std::int64_t id = db.BeginTrial(record);
      storage::TrialOutcome outcome;
      outcome.status = core::TrialStatus::kComplete;
      outcome.metrics = MetricsOf(rng, planned.skill, ++practice, assisted, !t.shadow.empty());
      outcome.actor = {"operator:test", ""};
      db.EndTrial(id, outcome);
    }
    if (session) db.EndSession(session->id, storage::SessionStatus::kComplete, "", {"test", ""});
  }
}

/// The MIG study: five training participants (MIG in set 2, OCIP as its shadow) and four
/// controls; sets 1 and 3 of ten trials (two blocks of five each), set 2 of five. T2 repeats an
/// aborted trial; C4's trial 7 of set 3 was aborted and never repeated.
inline std::vector<PlannedParticipant> MigPlan() {
  std::vector<PlannedParticipant> people;
  const char* codes[] = {"T1", "C1", "T2", "C2", "T3", "C3", "T4", "T5", "C4"};
  for (int i = 0; i < 9; ++i) {
    PlannedParticipant p;
    p.code = codes[i];
    p.group = p.code[0] == 'T' ? "training" : "control";
    p.skill = 0.15 + 0.08 * i;
    for (int set = 1; set <= 3; ++set) {
      for (int k = 1; k <= (set == 2 ? 5 : 10); ++k) {
        PlannedTrial t;
        t.set = set;
        t.trial = k;
        if (set == 2 && p.group == "training") {
          t.assistance = "mig";
          t.shadow = "ocip";
        }
        t.aborted_first = p.code == "T2" && set == 1 && k == 3;
        t.never_complete = p.code == "C4" && set == 3 && k == 7;
        p.trials.push_back(t);
      }
    }
    people.push_back(std::move(p));
  }
  return people;
}

/// The OCIP study: four trained (OCIP in session 1), three non-training (OCIP in session 2) and
/// four control participants; session 1 of ten trials, session 2 of fifteen (three blocks). K1
/// has a sixteenth trial in session 2 (a partial block the ANOVA leaves out); R3's trial 12 of
/// session 2 was aborted and never repeated.
inline std::vector<PlannedParticipant> OcipPlan() {
  std::vector<PlannedParticipant> people;
  const char* codes[] = {"R1", "N1", "K1", "R2", "N2", "K2", "R3", "N3", "K3", "R4", "K4"};
  for (int i = 0; i < 11; ++i) {
    PlannedParticipant p;
    p.code = codes[i];
    p.group = p.code[0] == 'R' ? "training" : p.code[0] == 'N' ? "non_training" : "control";
    p.skill = 0.2 + 0.06 * i;
    for (int session = 1; session <= 2; ++session) {
      const int trials = session == 1 ? 10 : (p.code == "K1" ? 16 : 15);
      for (int k = 1; k <= trials; ++k) {
        PlannedTrial t;
        t.session = session;
        t.trial = k;
        if ((p.group == "training" && session == 1) || (p.group == "non_training" && session == 2))
          t.assistance = "ocip";
        t.never_complete = p.code == "R3" && session == 2 && k == 12;
        p.trials.push_back(t);
      }
    }
    people.push_back(std::move(p));
  }
  return people;
}

}  // namespace hsc::app::science::test
