#pragma once

// Small builders shared by the storage tests, the probe and the benchmark: a study with an
// allocation table, an enrolled participant, a running session, and deterministic samples whose
// values depend on every index so that any mix-up shows.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "hsc/base/sha256.hpp"
#include "hsc/core/records/device_sample.hpp"
#include "hsc/storage/database.hpp"

namespace hsc::storage::testing {

inline StudyRecord MakeStudy(Database& db, const std::string& code = "mig-test",
                             int rows_per_stratum = 64) {
  StudyRecord study;
  study.code = code;
  study.title = "Test study \"quoted\", with a comma";
  study.protocol_json = R"({"name": ")" + code + R"(", "groups": ["control", "training"]})";
  StudyRecord stored = db.CreateStudy(study, {"test", "set-up"});
  std::vector<AllocationRow> rows;
  for (const char* stratum : {"all", "sex=F", "sex=M"}) {
    for (int i = 1; i <= rows_per_stratum; ++i) {
      rows.push_back({stratum, i, i % 3 == 0 ? "control" : "training"});
    }
  }
  std::string table;
  for (const auto& r : rows)
    table += r.stratum + "," + std::to_string(r.sequence) + "," + r.group_code + "\n";
  db.ImportAllocationTable(stored.id, rows, base::Sha256Hex(table), {"statistician", "import"});
  return *db.FindStudy(code);
}

inline ParticipantRecord MakeParticipant(Database& db, std::int64_t study_id,
                                         const std::string& code,
                                         const std::string& stratum = "all") {
  ParticipantRecord p;
  p.study_id = study_id;
  p.code = code;
  p.sex = "F";
  p.age_band = "18-29";
  p.handedness = "right";
  p.stratum = stratum;
  p.consent_version = "v1.2";
  return db.EnrolParticipant(p, {"operator:test", "eligible"});
}

inline SessionRecord MakeSession(Database& db, std::int64_t participant_id, int number = 1) {
  SessionRecord s;
  s.participant_id = participant_id;
  s.session_number = number;
  s.operator_name = "operator:test";
  s.station = "station-1";
  s.software_version = "0.1.0";
  s.setup.arm_mass_kg = 2.5;
  s.setup.shoulder_x_m = -0.1;
  s.setup.shoulder_y_m = 0.35;
  s.setup.shoulder_z_m = 0.0;
  s.setup.limit_left_m = -0.25;
  s.setup.limit_right_m = 0.25;
  s.setup.k_cart = 4.0;
  s.setup.extra_json = R"({"chair_height_cm": 48})";
  return db.StartSession(s, {"operator:test", "scheduled"});
}

inline TrialRecord MakeTrial(std::int64_t session_id, int set, int trial, int attempt = 1) {
  TrialRecord t;
  t.session_id = session_id;
  t.set_number = set;
  t.trial_number = trial;
  t.attempt = attempt;
  t.assistance = set == 2 ? "mig" : "none";
  t.shadow_criterion = "mig";
  t.parameters_json = R"({"t_s": 0.0166667, "duration_s": 30, "dead_band_m_s2": 0.5})";
  return t;
}

/// Sample `i` of trial `key`: every field differs with both.
inline SampleRecord MakeSample(std::int64_t key, std::int64_t i) {
  const double k = static_cast<double>(key);
  const double x = static_cast<double>(i);
  SampleRecord s;
  s.t_s = x / 60.0;
  s.theta_rad = std::sin(0.01 * x + k);
  s.theta_dot_rad_s = std::cos(0.02 * x + k) * 3.0;
  s.x_c_m = 0.001 * x - 0.1 * k;
  s.x_c_dot_m_s = 1.0 / (1.0 + x) + k;
  s.u_user_m_s2 = std::sin(x) * 7.0;
  if (i % 11 != 10) s.u_c_m_s2 = std::cos(x) * 5.0;  // absent where the controller did not run
  s.accepted = (i + key) % 4 != 0;
  s.u_applied_m_s2 = s.accepted ? s.u_user_m_s2 : 0.0;
  if (i % 5 != 0) s.criterion_value = -0.5 + 1e-3 * x;
  if (i % 7 != 0) s.shadow_accepted = i % 3 == 0;
  if (i % 7 != 0) s.shadow_value = 1e-9 * x * x - k;
  s.handle_force_n = 12.5 * std::sin(0.3 * x) + k;
  return s;
}

/// Device sample `i` of trial `key` with only its stored members set (record_fields.hpp,
/// kDeviceSampleFields), each a value float32 holds exactly, so a loaded sample equals it; the
/// mode and the fault bits take every bit pattern the stored flags can hold.
inline core::DeviceSample MakeDeviceSample(std::int64_t key, std::int64_t i) {
  const double x = static_cast<double>(i);
  core::DeviceSample d;
  d.time_s = x / 1000.0;
  d.p_m = static_cast<float>(0.1 * std::sin(0.001 * x) + 0.01 * static_cast<double>(key));
  d.v_mps = static_cast<float>(0.1 * std::cos(0.001 * x));
  d.a_mps2 = static_cast<float>(-1e-4 * std::sin(0.001 * x));
  d.force_n[0] = static_cast<float>(5.0 * std::sin(0.01 * x));
  d.u_user_mps2 = static_cast<float>(0.4 * std::cos(0.01 * x));
  const auto bits = static_cast<std::uint32_t>((i * 2654435761u) ^ static_cast<std::uint64_t>(key));
  d.mode = static_cast<core::DeviceMode>(bits >> 24);
  d.faults = bits & 0x00FFFFFFU;
  return d;
}

inline TrialOutcome MakeOutcome(std::int64_t key) {
  TrialOutcome o;
  o.status = core::TrialStatus::kComplete;
  core::TrialMetrics& m = o.metrics.emplace();
  m.success = key % 2 == 0;
  m.time_to_success_s = 3.25 + static_cast<double>(key);
  m.balance_time_s = 0.1 * static_cast<double>(key);
  m.rms_error = 0.63 - 1e-3 * static_cast<double>(key);
  m.ergodic_metric = 1.0 / (3.0 + static_cast<double>(key));
  m.actions = 900;
  if (key % 3 != 0) {
    m.pra = 0.25;
    m.rejected_actions = 225;
  }
  m.shadow_pra = 0.125 + 1e-4 * static_cast<double>(key);
  m.shadow_rejected_actions = 112 + static_cast<int>(key % 5);
  o.timing.ticks = 1800;
  o.timing.tick_period_mean_s = 1.0 / 60.0;
  o.timing.tick_jitter_p99_s = 2.5e-4;
  o.timing.tick_jitter_max_s = 1.1e-3;
  o.timing.overruns = 0;
  o.timing.device_round_trip_p99_s = 4.0e-4;
  o.actor = {"operator:test", ""};
  return o;
}

}  // namespace hsc::storage::testing
