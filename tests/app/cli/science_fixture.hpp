#pragma once

// Study data for the science report's tests: small MIG and OCIP studies built by hand, with
// hand-computable statistics, and a small study recorded through the same command functions
// `hsc` runs.

#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "hsc/app/cli/science_data.hpp"
#include "hsc/app/cli/session_command.hpp"
#include "hsc/app/cli/station_commands.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app::science::test {

inline Trial MakeTrial(int session, int set, int number, const std::string& assistance,
                       double balance, double success, std::optional<double> pra = std::nullopt) {
  Trial t;
  t.session_number = session;
  t.set_number = set;
  t.trial_number = number;
  t.assistance = assistance;
  core::TrialMetrics& m = t.metrics.emplace();
  m.balance_time_s = balance;
  m.success = success != 0.0;
  m.time_to_success_s = 30.0 - balance;
  m.rms_error = 0.5;
  m.ergodic_metric = 0.4;
  m.pra = pra;
  return t;
}

// Four MIG-study participants: training T1, T2 (set 2 assisted by MIG), control C1, C2. Sets 1
// and 3 have ten trials, set 2 two. Balance time: T1 1 then 2 (trials 1–5, 6–10), T2 3 then 4,
// controls 0; set 2: T1 {2, 4}, T2 {6, 8}, C1 {1, 1}, C2 {3, 3}.
inline StudyData MigStudy() {
  StudyData data;
  data.study_code = "mig-test";
  const struct {
    const char* code;
    bool training;
    double first_half, second_half;
    double set2[2];
    double success2[2];
  } people[] = {{"T1", true, 1, 2, {2, 4}, {1, 1}},
                {"T2", true, 3, 4, {6, 8}, {1, 0}},
                {"C1", false, 0, 0, {1, 1}, {0, 0}},
                {"C2", false, 0, 0, {3, 3}, {1, 0}}};
  for (const auto& who : people) {
    Participant p;
    p.code = who.code;
    p.group = who.training ? "training" : "control";
    for (int set : {1, 2, 3}) {
      const int trials = set == 2 ? 2 : 10;
      for (int k = 1; k <= trials; ++k) {
        if (set == 2) {
          p.trials.push_back(MakeTrial(1, 2, k, who.training ? "mig" : "none", who.set2[k - 1],
                                       who.success2[k - 1],
                                       who.training ? std::optional<double>(0.1) : std::nullopt));
        } else {
          p.trials.push_back(
              MakeTrial(1, set, k, "none", k <= 5 ? who.first_half : who.second_half, 0.0));
        }
      }
    }
    data.participants.push_back(std::move(p));
  }
  return data;
}

// Two OCIP-study participants: P1 assisted in session 1, P2 in session 2; three trials each.
// Balance: P1 assisted {2, 3, 4}, unassisted {1, 1, 1}; P2 assisted {1, 2, 3}, unassisted
// {0, 1, 2}. Success: P1 assisted {1, 1, 0}, unassisted {0, 0, 0}; P2 assisted {1, 1, 1},
// unassisted {1, 0, 0}.
inline StudyData OcipStudy() {
  StudyData data;
  data.study_code = "ocip-test";
  Participant p1;
  p1.code = "P1";
  Participant p2;
  p2.code = "P2";
  const double b1a[] = {2, 3, 4}, b1u[] = {1, 1, 1}, b2a[] = {1, 2, 3}, b2u[] = {0, 1, 2};
  const double s1a[] = {1, 1, 0}, s1u[] = {0, 0, 0}, s2a[] = {1, 1, 1}, s2u[] = {1, 0, 0};
  for (int k = 0; k < 3; ++k)
    p1.trials.push_back(MakeTrial(1, 1, k + 1, "ocip", b1a[k], s1a[k], 0.3));
  for (int k = 0; k < 3; ++k) p1.trials.push_back(MakeTrial(2, 1, k + 1, "none", b1u[k], s1u[k]));
  for (int k = 0; k < 3; ++k) p2.trials.push_back(MakeTrial(1, 1, k + 1, "none", b2u[k], s2u[k]));
  for (int k = 0; k < 3; ++k)
    p2.trials.push_back(MakeTrial(2, 1, k + 1, "ocip", b2a[k], s2a[k], 0.2));
  data.participants = {p1, p2};
  return data;
}

// ---- a small recorded study ----

// The demo protocol with one 4-s trial per set and short rests.
inline std::string ShortProtocol(const hsc::test::TempDir& dir) {
  std::ifstream in(std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json");
  nlohmann::json p = nlohmann::json::parse(in);
  for (auto& set : p["sessions"][0]["sets"]) set["trials"] = 1;
  p["timing"]["trial_duration_s"] = 4.0;
  p["timing"]["countdown_s"] = 0.5;
  p["timing"]["rest_between_trials_s"] = 0.5;
  p["timing"]["rest_between_sets_s"] = 0.5;
  const std::string path = (dir / "short.json").string();
  std::ofstream(path) << p.dump(2);
  return path;
}

struct RecordedStudy {
  hsc::test::TempDir dir{"hsc-science"};
  std::string db = (dir / "hsc.db").string();

  RecordedStudy() {
    std::ostringstream out;
    const std::string protocol = ShortProtocol(dir);
    RunInit(db, out);
    AllocationOptions allocation;
    allocation.protocol_path = protocol;
    allocation.seed = 7;
    allocation.size = 2;
    allocation.block_sizes = {2};
    allocation.out_path = (dir / "table.csv").string();
    RunAllocationGenerate(allocation, out);
    StudyCreateOptions study;
    study.db_path = db;
    study.protocol_path = protocol;
    study.allocation_path = allocation.out_path;
    RunStudyCreate(study, out);
    const double skills[] = {0.3, 0.7};
    for (int i = 0; i < 2; ++i) {
      EnrollOptions e;
      e.db_path = db;
      e.code = "S" + std::to_string(i);
      e.sex = "F";
      e.age = 30;
      e.handedness = "right";
      e.consent_version = "demo-consent-1.0";
      e.synthetic_skill = skills[i];
      RunEnroll(e, out);
      SessionRunOptions s;
      s.db_path = db;
      s.code = e.code;
      s.device = "inprocess";
      s.clock = "lockstep";
      s.display = "none";
      s.auto_start = true;
      s.progress = false;
      s.participant_model =
          "synthetic:skill=" + std::to_string(skills[i]) + ",seed=" + std::to_string(11 + i);
      RunSession(s, out);
    }
  }
};

}  // namespace hsc::app::science::test
