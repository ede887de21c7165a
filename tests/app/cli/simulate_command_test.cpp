#include "hsc/app/cli/simulate_command.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "hsc/app/cli/station.hpp"
#include "hsc/base/utc_time.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app {
namespace {

// The demo protocol (3 sets of 3 trials, MIG in set 2 for the assisted group, a MIG shadow
// for the other) with 6-s trials and 1-s countdowns and rests, written next to `db`, so a run
// takes a few seconds even under sanitizers.
std::string ShortDemoProtocol(const std::string& db) {
  std::ifstream in(std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json");
  nlohmann::json protocol = nlohmann::json::parse(in);
  protocol["timing"]["trial_duration_s"] = 6.0;
  protocol["timing"]["countdown_s"] = 1.0;
  protocol["timing"]["rest_between_trials_s"] = 1.0;
  protocol["timing"]["rest_between_sets_s"] = 1.0;
  const std::string path = db + ".protocol.json";
  std::ofstream(path) << protocol.dump(2);
  return path;
}

SimulateOptions Tiny(const std::string& db, int jobs) {
  SimulateOptions options;
  options.protocol_path = ShortDemoProtocol(db);
  options.db_path = db;
  options.seed = 42;
  options.participants = 2;
  options.jobs = jobs;
  options.start_date = "2026-03-02";
  options.progress = SimulateOptions::Progress::kNone;
  return options;
}

// Everything stored about a participant's trials that must not depend on the run: the
// participant's group and skill, each trial's position, assistance and metrics, every sample.
struct Stored {
  std::vector<std::string> rows;
};

Stored Load(const std::string& db_path) {
  Stored stored;
  storage::Database db = OpenStation(db_path, "test");
  const StudyContext context = LoadStudy(db, "");
  for (const storage::ParticipantRecord& p : db.ListParticipants(context.study.id)) {
    std::ostringstream row;
    row.precision(17);
    row << p.code << " " << p.group_code << " " << p.synthetic_skill.value_or(-1.0);
    stored.rows.push_back(row.str());
    for (const storage::SessionRecord& s : db.ListSessions(p.id)) {
      std::ostringstream session;
      session << p.code << " session " << s.session_number << " "
              << base::FormatUtc(s.started_at).substr(0, 10) << " " << static_cast<int>(s.status);
      stored.rows.push_back(session.str());
      for (const storage::TrialRecord& t : db.ListTrialsOfSession(s.id)) {
        std::ostringstream trial;
        trial.precision(17);
        trial << p.code << " " << s.session_number << "." << t.set_number << "." << t.trial_number
              << "." << t.attempt << " " << t.assistance << " " << static_cast<int>(t.status);
        if (const std::optional<core::TrialMetrics>& m = t.metrics) {
          trial << " " << m->success << " " << m->balance_time_s << " " << m->time_to_success_s
                << " " << m->rms_error << " " << m->ergodic_metric << " " << m->pra.value_or(-1)
                << " " << m->shadow_pra.value_or(-1);
        } else {
          trial << " no metrics";
        }
        stored.rows.push_back(trial.str());
        for (const storage::SampleRecord& x : db.LoadSamples(t.id)) {
          std::ostringstream sample;
          sample.precision(17);
          sample << x.t_s << " " << x.theta_rad << " " << x.theta_dot_rad_s << " " << x.x_c_m << " "
                 << x.x_c_dot_m_s << " " << x.u_user_m_s2 << " " << x.u_c_m_s2 << " "
                 << x.u_applied_m_s2 << " " << x.accepted << " " << x.criterion_value.value_or(-1)
                 << " " << x.shadow_accepted.value_or(false) << " " << x.shadow_value.value_or(-1)
                 << " " << x.handle_force_n;
          stored.rows.push_back(sample.str());
        }
      }
    }
  }
  return stored;
}

TEST(SimulateCommand, TheSameSeedStoresTheSameTrialsWhateverTheJobCount) {
  hsc::test::TempDir dir("hsc-simulate");
  const std::string a = (dir / "a.db").string();
  const std::string b = (dir / "b.db").string();
  std::ostringstream out;
  ASSERT_EQ(RunSimulate(Tiny(a, 2), out), 0) << out.str();
  ASSERT_EQ(RunSimulate(Tiny(b, 1), out), 0) << out.str();
  const Stored first = Load(a);
  const Stored second = Load(b);
  // 2 participants, 1 session of 3 sets of 3 trials, 360 samples each.
  ASSERT_GT(first.rows.size(), 2u * 9u * 360u);
  ASSERT_EQ(first.rows.size(), second.rows.size());
  for (std::size_t i = 0; i < first.rows.size(); ++i) {
    ASSERT_EQ(first.rows[i], second.rows[i]) << "row " << i;
  }
  // Enrolment and the session are dated from the simulated start, not today.
  EXPECT_NE(first.rows[1].find("2026-03-02"), std::string::npos) << first.rows[1];
  EXPECT_NE(out.str().find("simulation complete"), std::string::npos) << out.str();
}

TEST(SimulateCommand, ADifferentSeedGivesDifferentParticipants) {
  hsc::test::TempDir dir("hsc-simulate");
  SimulateOptions options = Tiny((dir / "a.db").string(), 1);
  options.participants = 1;
  std::ostringstream out;
  ASSERT_EQ(RunSimulate(options, out), 0) << out.str();
  options.db_path = (dir / "b.db").string();
  options.seed = 43;
  ASSERT_EQ(RunSimulate(options, out), 0) << out.str();
  EXPECT_NE(Load((dir / "a.db").string()).rows.front(), Load((dir / "b.db").string()).rows.front());
}

void ExpectError(const SimulateOptions& options, const std::string& fragment) {
  std::ostringstream out;
  try {
    RunSimulate(options, out);
    FAIL() << "expected an error naming '" << fragment << "'";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(SimulateCommand, BadInputIsRefusedByNameBeforeAnythingRuns) {
  hsc::test::TempDir dir("hsc-simulate");
  const std::string db = (dir / "s.db").string();
  SimulateOptions options = Tiny(db, 0);
  ExpectError(options, "--jobs");
  options = Tiny(db, 2);
  options.participants = -1;
  ExpectError(options, "--participants");
  options = Tiny(db, 2);
  options.start_date = "2026-13-40";
  ExpectError(options, "--start-date");
  options = Tiny(db, 2);
  options.protocol_path = (dir / "missing.json").string();
  ExpectError(options, "missing.json");
  options = Tiny(db, 2);
  options.db_path.clear();
  ExpectError(options, "--db");
}

TEST(SimulateCommand, ADatabaseThatAlreadyHoldsTheStudyIsRefused) {
  hsc::test::TempDir dir("hsc-simulate");
  SimulateOptions options = Tiny((dir / "s.db").string(), 1);
  options.participants = 1;
  std::ostringstream out;
  ASSERT_EQ(RunSimulate(options, out), 0) << out.str();
  ExpectError(options, "already holds study");
}

}  // namespace
}  // namespace hsc::app
