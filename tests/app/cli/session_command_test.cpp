#include "hsc/app/cli/session_command.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "hsc/app/cli/session_display.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/base/utc_time.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/ui/scene_geometry.hpp"
#include "station_fixture.hpp"

namespace hsc::app {
namespace {

using test::Station;

SessionRunOptions InProcess(const Station& station, const std::string& code) {
  SessionRunOptions options;
  options.db_path = station.db;
  options.code = code;
  options.device = "inprocess";
  options.clock = "lockstep";
  options.display = "none";
  options.auto_start = true;
  options.participant_model = "synthetic:skill=0.5,seed=3";
  return options;
}

std::vector<storage::TrialRecord> TrialsOf(const std::string& db_path, const std::string& code) {
  storage::Database db = OpenStation(db_path, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, code);
  return db.ListTrialsOfParticipant(p->id);
}

TEST(SessionCommand, RunsTheDueSessionAndStoresEveryTrialWithOneSamplePerFilterTick) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  EXPECT_EQ(RunSession(InProcess(station, "P01"), out), 0) << out.str();
  const std::vector<storage::TrialRecord> trials = TrialsOf(station.db, "P01");
  ASSERT_EQ(trials.size(), 9u) << out.str();
  {
    storage::Database db = OpenStation(station.db, "test");
    for (const storage::TrialRecord& t : trials) {
      EXPECT_EQ(t.status, core::TrialStatus::kComplete);
      EXPECT_EQ(t.attempt, 1);
      EXPECT_EQ(db.LoadSamples(t.id).size(), 1800u) << "30 s at 60 Hz";
      EXPECT_EQ(t.samples_dropped, 0);
      EXPECT_TRUE(t.metrics.has_value());
      EXPECT_NE(t.parameters_json.find("\"sac\""), std::string::npos);
    }
  }
  // Set 2 of whichever group: the assisted group has a PRA, the other a shadow PRA.
  ASSERT_TRUE(trials[3].metrics && trials[0].metrics);
  EXPECT_TRUE(trials[3].metrics->pra.has_value() || trials[3].metrics->shadow_pra.has_value());
  EXPECT_FALSE(trials[0].metrics->pra.has_value()) << "set 1 is unassisted";
  // Nothing more is due.
  EXPECT_THROW(RunSession(InProcess(station, "P01"), out), CommandError);
}

TEST(SessionCommand, AWithdrawnParticipantGetsNoSessionAndNothingIsWritten) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  RunWithdraw(station.db, "", "P01", "moved away", "op", out);
  try {
    RunSession(InProcess(station, "P01"), out);
    FAIL() << "a withdrawn participant ran a session";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("withdrawn"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(TrialsOf(station.db, "P01").empty());
}

TEST(SessionCommand, AnUnknownCodeAndForceWithoutAReasonAreClearErrors) {
  Station station;
  std::ostringstream out;
  try {
    RunSession(InProcess(station, "NOPE"), out);
    FAIL();
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("no participant with code 'NOPE'"), std::string::npos);
  }
  RunEnroll(station.Candidate("P01"), out);
  SessionRunOptions forced = InProcess(station, "P01");
  forced.force = true;
  EXPECT_THROW(RunSession(forced, out), CommandError);
}

// Paced lockstep (--lockstep-speed S) sleeps each period to its share of wall time, so a
// session takes at least its simulated time over S: here the 9 trials' 270 s at 400 times real
// time, at least 0.675 s (a lower bound: a sleep never ends early). Without lockstep, or with a
// negative speed, it is refused before anything is written.
TEST(SessionCommand, APacedLockstepSessionTakesAtLeastItsTimeOverTheSpeedAndOtherwiseIsRefused) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  for (const auto& [clock, speed] : {std::pair{"realtime", 10.0}, std::pair{"lockstep", -1.0}}) {
    SessionRunOptions refused = InProcess(station, "P01");
    refused.clock = clock;
    refused.lockstep_speed = speed;
    try {
      RunSession(refused, out);
      ADD_FAILURE() << clock << " " << speed;
    } catch (const CommandError& e) {
      EXPECT_NE(std::string(e.what()).find("--lockstep-speed"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--clock lockstep"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(TrialsOf(station.db, "P01").empty());
  SessionRunOptions paced = InProcess(station, "P01");
  paced.lockstep_speed = 400.0;
  const auto begin = std::chrono::steady_clock::now();
  EXPECT_EQ(RunSession(paced, out), 0) << out.str();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  EXPECT_EQ(TrialsOf(station.db, "P01").size(), 9u);
  EXPECT_GE(wall_s, 9 * 30.0 / 400.0);
}

TEST(SessionCommand, AWindowWithoutADisplayIsRefusedBeforeAnythingIsWritten) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  SessionRunOptions options = InProcess(station, "P01");
  options.display = "window";
  const char* saved = getenv("DISPLAY");
  const std::string saved_value = saved ? saved : "";
  unsetenv("DISPLAY");
  try {
    RunSession(options, out);
    ADD_FAILURE() << "a window opened without a display";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("DISPLAY"), std::string::npos) << e.what();
  }
  if (saved) setenv("DISPLAY", saved_value.c_str(), 1);
  storage::Database db = OpenStation(station.db, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
  EXPECT_TRUE(db.ListSessions(p->id).empty());
}

TEST(SessionCommand, AnInterruptedSessionResumesWithANewAttemptAndKeepsTheOldSamples) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  std::int64_t interrupted_trial = 0;
  {
    // A session whose program died during set 1, trial 2: trial 1 complete, trial 2 running.
    storage::Database db = OpenStation(station.db, "test");
    const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
    storage::SessionRecord session;
    session.participant_id = p->id;
    session.session_number = 1;
    session.started_at = base::NowUtc();
    const storage::SessionRecord s = db.StartSession(session, {"test", ""});
    for (int trial = 1; trial <= 2; ++trial) {
      storage::TrialRecord t;
      t.session_id = s.id;
      t.set_number = 1;
      t.trial_number = trial;
      t.assistance = "none";
      t.started_at = base::NowUtc();
      const std::int64_t id = db.BeginTrial(t);
      std::vector<storage::SampleRecord> samples(120);
      for (std::size_t i = 0; i < samples.size(); ++i) samples[i].t_s = (i + 1) / 60.0;
      db.AppendSamples(id, 0, samples);
      if (trial == 1) {
        storage::TrialOutcome done;
        done.ended_at = base::NowUtc();
        db.EndTrial(id, done);
      } else {
        interrupted_trial = id;
      }
    }
  }
  // `session run` points to `session resume`.
  try {
    RunSession(InProcess(station, "P01"), out);
    FAIL();
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("hsc session resume"), std::string::npos) << e.what();
  }
  SessionRunOptions resume = InProcess(station, "P01");
  resume.resume = true;
  EXPECT_EQ(RunSession(resume, out), 0) << out.str();
  const std::vector<storage::TrialRecord> trials = TrialsOf(station.db, "P01");
  ASSERT_EQ(trials.size(), 10u);
  storage::Database db = OpenStation(station.db, "test");
  const storage::TrialRecord old = db.GetTrial(interrupted_trial);
  EXPECT_EQ(old.status, core::TrialStatus::kIncomplete);
  EXPECT_EQ(db.LoadSamples(interrupted_trial).size(), 120u) << "committed samples are kept";
  int reruns = 0;
  int complete = 0;
  for (const storage::TrialRecord& t : trials) {
    if (t.set_number == 1 && t.trial_number == 2 && t.attempt == 2) {
      ++reruns;
      EXPECT_EQ(t.status, core::TrialStatus::kComplete);
    }
    complete += t.status == core::TrialStatus::kComplete ? 1 : 0;
  }
  EXPECT_EQ(reruns, 1);
  EXPECT_EQ(complete, 9) << "trial 1 once, trial 2 as attempt 2, then the other seven";
}

TEST(SessionCommand, TheSetUpTheDeviceAcknowledgedIsStoredWithTheSessionAndAuditedStepByStep) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  SessionRunOptions options = InProcess(station, "P01");
  options.arm_mass_kg = 3.25;
  options.inertia_kg = 5.0;
  options.shoulder = "0.01,-0.29,0.02";
  options.limits = "-0.4,0.35";
  ASSERT_EQ(RunSession(options, out), 0) << out.str();
  storage::Database db = OpenStation(station.db, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
  const std::vector<storage::SessionRecord> sessions = db.ListSessions(p->id);
  ASSERT_EQ(sessions.size(), 1u);
  const storage::SessionSetup& setup = sessions[0].setup;
  EXPECT_EQ(setup.arm_mass_kg, 3.25);
  EXPECT_EQ(setup.shoulder_x_m, 0.01);
  EXPECT_EQ(setup.shoulder_y_m, -0.29);
  EXPECT_EQ(setup.shoulder_z_m, 0.02);
  EXPECT_EQ(setup.limit_left_m, -0.4);
  EXPECT_EQ(setup.limit_right_m, 0.35);
  const nlohmann::json extra = nlohmann::json::parse(setup.extra_json);
  EXPECT_EQ(extra["inertia_kg"], 5.0);
  EXPECT_EQ(extra["force_sensor_zeroed"], true);
  ASSERT_EQ(extra["force_offset_n"].size(), 3u);
  ASSERT_EQ(extra["setup_steps"].size(), 4u);
  EXPECT_EQ(extra["setup_steps"][0]["step"], "zero force sensor");
  EXPECT_EQ(extra["setup_steps"][0]["device_reported"]["force_offset_n"], extra["force_offset_n"]);
  EXPECT_EQ(extra["setup_steps"][1]["device_reported"]["arm_mass_kg"], 3.25);
  EXPECT_EQ(extra["setup_steps"][2]["device_reported"]["limits"]["x_max_m"], 0.35);
  EXPECT_EQ(extra["setup_steps"][3]["step"], "display check");
  for (const auto& step : extra["setup_steps"]) EXPECT_EQ(step["scripted"], true);
  EXPECT_EQ(extra["display"], "none");
  // One audit event per step, with the session, who and the values.
  std::vector<storage::AuditEvent> steps;
  for (const storage::AuditEvent& e : db.ListEvents({.session_id = sessions[0].id})) {
    if (e.what.rfind("session setup: ", 0) == 0) steps.push_back(e);
  }
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(steps[0].what, "session setup: zero force sensor");
  EXPECT_EQ(steps[1].what, "session setup: arm model");
  EXPECT_EQ(steps[2].what, "session setup: workspace");
  EXPECT_EQ(steps[3].what, "session setup: display check");
  EXPECT_NE(steps[0].who.find("operator:operator"), std::string::npos) << steps[0].who;
  EXPECT_NE(steps[0].who.find("scripted"), std::string::npos) << steps[0].who;
  EXPECT_NE(steps[1].why.find("3.25"), std::string::npos) << steps[1].why;
  EXPECT_NE(steps[2].details_json.find("\"x_min_m\":-0.4"), std::string::npos)
      << steps[2].details_json;
  // Every trial ran with that set-up.
  for (const storage::TrialRecord& t : db.ListTrialsOfSession(sessions[0].id)) {
    const nlohmann::json parameters = nlohmann::json::parse(t.parameters_json);
    EXPECT_EQ(parameters["device"]["arm_mass_kg"], 3.25);
    EXPECT_EQ(parameters["device"]["limit_x_max_m"], 0.35);
  }
}

// A view as an operator at a window: the start key whenever the console waits for one (a set-up
// step, the start, a set break), and one typed note in the first trial it shows (unpaced, a
// whole trial can pass between two frames), with the moment its console showed then.
class OperatorAtAView : public SessionView {
 public:
  void Show(const ui::ConsoleStatus& status, const ui::Image& participant,
            const ui::Image& console) override {
    ++frames;
    drawn = drawn || (!participant.empty() && !console.empty());
    const bool waiting = status.setup_prompt.find("Space / S: done") != std::string::npos ||
                         status.runner_state == ui::RunnerState::kReady ||
                         status.runner_state == ui::RunnerState::kSetBreak;
    // One key per frame while it waits, as a person pressing until the console moves on.
    if (waiting) pending_.push_back(OperatorIntent::kStartOrContinue);
    if (status.runner_state == ui::RunnerState::kTrial && !noted_) {
      notes_.push_back("participant yawns");
      noted_ = true;
      noted_at = "set " + std::to_string(status.set_number) + ", trial " +
                 std::to_string(status.trial_number) + ", attempt 1, trial time " +
                 std::to_string(status.trial_time_s) + " s";
    }
  }
  std::vector<OperatorIntent> TakeIntents() override { return std::exchange(pending_, {}); }
  std::vector<std::string> TakeNotes() override { return std::exchange(notes_, {}); }

  int frames = 0;
  bool drawn = false;
  std::string noted_at;  ///< The console's moment when the note was typed.

 private:
  std::vector<OperatorIntent> pending_;
  std::vector<std::string> notes_;
  bool noted_ = false;
};

TEST(SessionCommand, AViewGetsEveryScreenAndItsKeysAndNotesReachTheSessionAsTheConsolesDo) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  SessionRunOptions options = InProcess(station, "P01");
  options.auto_start = false;
  options.display = "station";
  OperatorAtAView view;
  options.view = &view;
  ASSERT_EQ(RunSession(options, out), 0) << out.str();
  EXPECT_GT(view.frames, 9) << "a frame at least per trial";
  EXPECT_TRUE(view.drawn);
  storage::Database db = OpenStation(station.db, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
  const std::vector<storage::SessionRecord> sessions = db.ListSessions(p->id);
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].status, storage::SessionStatus::kComplete);
  EXPECT_EQ(nlohmann::json::parse(sessions[0].setup.extra_json)["display"], "station");
  int steps = 0;
  int notes = 0;
  for (const storage::AuditEvent& e : db.ListEvents({.session_id = sessions[0].id})) {
    if (e.what.rfind("session setup: ", 0) == 0) {
      ++steps;
      EXPECT_EQ(e.who, "operator:operator") << "confirmed, not scripted";
      EXPECT_EQ(e.why.rfind("confirmed on the console: ", 0), 0u) << e.why;
    }
    if (e.what == "note") {
      ++notes;
      EXPECT_EQ(e.why, "participant yawns (at " + view.noted_at + ")");
    }
  }
  EXPECT_EQ(steps, 4);
  EXPECT_EQ(notes, 1);
}

TEST(SessionCommand, ASetUpTheDeviceRefusesStopsBeforeAnyTrialAndWritesNothing) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  std::size_t events_before = 0;
  {
    storage::Database db = OpenStation(station.db, "test");
    events_before = db.ListEvents().size();
  }
  SessionRunOptions options = InProcess(station, "P01");
  options.limits = "-0.5,0.59";  // beyond the 0.6 m reach about the default shoulder
  try {
    RunSession(options, out);
    ADD_FAILURE() << "a session ran with limits outside the hardware workspace";
  } catch (const CommandError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("set shoulder and limits: refused"), std::string::npos) << what;
    EXPECT_NE(what.find("x=0.59"), std::string::npos) << what;
    EXPECT_NE(what.find("expected x in ["), std::string::npos) << what;
    EXPECT_NE(what.find("nothing stored"), std::string::npos) << what;
  }
  // A pair refused together: this shoulder reaches |x| <= 0.487 m, so -0.5 is out.
  options.shoulder = "0,-0.35,0";
  options.limits = "-0.5,0.45";
  try {
    RunSession(options, out);
    ADD_FAILURE() << "a session ran with limits outside the workspace about its shoulder";
  } catch (const CommandError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("shoulder (0, -0.35, 0) m: workspace limit x=-0.5 m: outside the 0.6 m "
                        "reach about the shoulder: expected x in [-0.487, 0.487] m"),
              std::string::npos)
        << what;
  }
  storage::Database db = OpenStation(station.db, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
  EXPECT_TRUE(db.ListSessions(p->id).empty());
  EXPECT_EQ(db.ListEvents().size(), events_before);
}

TEST(SessionCommand, SetUpValuesOutOfRangeAreRefusedNamingTheOptionAndTheRange) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  struct Case {
    std::function<void(SessionRunOptions&)> change;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](SessionRunOptions& o) { o.arm_mass_kg = 0.0; },
       "--arm-mass-kg 0: expected in (0, 20] kg"},
      {[](SessionRunOptions& o) { o.inertia_kg = -1.0; },
       "--inertia-kg -1: expected in [0, 50] kg"},
      {[](SessionRunOptions& o) { o.shoulder = "0,-0.3"; }, "--shoulder '0,-0.3': expected X,Y,Z"},
      {[](SessionRunOptions& o) { o.shoulder = "0,0.2,0"; }, "--shoulder 0,0.2,0: expected behind"},
      {[](SessionRunOptions& o) { o.limits = "0.1,0.4"; },
       "--limits 0.1,0.4: expected LEFT < 0 < RIGHT"},
      {[](SessionRunOptions& o) { o.limits = "-0.3,abc"; }, "'abc' is not a finite number"},
  };
  for (const Case& c : cases) {
    SessionRunOptions options = InProcess(station, "P01");
    c.change(options);
    try {
      RunSession(options, out);
      ADD_FAILURE() << "accepted: " << c.expected;
    } catch (const CommandError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
  storage::Database db = OpenStation(station.db, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
  EXPECT_TRUE(db.ListSessions(p->id).empty());
}

TEST(SessionCommand, AReplayParticipantPushingRightMovesTheStoredAndDrawnCartRight) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  const std::string trace = (station.dir / "push.csv").string();
  {
    std::ofstream csv(trace);
    csv << "t_s,handle_force_n\n";
    // +x from each trial's start on (nobody pushes before it, so the sensor is zeroed at rest).
    for (int i = 0; i < 400; ++i) csv << i * 0.1 << ",4.0\n";
  }
  SessionRunOptions options = InProcess(station, "P01");
  options.participant_model = "replay:" + trace;
  RunSession(options, out);
  const std::vector<storage::TrialRecord> trials = TrialsOf(station.db, "P01");
  ASSERT_FALSE(trials.empty());
  storage::Database db = OpenStation(station.db, "test");
  const std::vector<storage::SampleRecord> samples = db.LoadSamples(trials.front().id);
  ASSERT_GT(samples.size(), 60u);
  EXPECT_GT(samples[60].x_c_m, samples[0].x_c_m + 0.1) << "the cart moved right in one second";
  EXPECT_GT(samples[60].handle_force_n, 0.0);
  ui::DisplayConfig config;
  const ui::SceneGeometry geometry = ui::MakeSceneGeometry(config);
  EXPECT_GT(ui::CartPixelX(geometry, samples[60].x_c_m),
            ui::CartPixelX(geometry, samples[0].x_c_m));
}

std::string GroupOf(const std::string& db_path, const std::string& code) {
  storage::Database db = OpenStation(db_path, "test");
  return LoadParticipant(db, code, "").second.group_code;
}

// The end-to-end sign of a replay: an assisted trial of a synthetic participant, exported, and
// its 1 kHz device file replayed as the participant model of another participant's session in
// the same group. Each of that session's MIG trials (same parameters, replay aligned to the
// trial start) reproduces the stored accept/reject decisions, u_user and the task state tick
// for tick, bit for bit. The demo study with sets of 1, 2 and 1 trials keeps it fast.
TEST(SessionCommand, AnExportedTrialReplayedThroughTheWholeRunnerReproducesItsDecisions) {
  hsc::test::TempDir protocol_dir;
  const std::string protocol = (protocol_dir / "demo-short.json").string();
  {
    std::ifstream in(test::DemoProtocol());
    nlohmann::json json = nlohmann::json::parse(in);
    for (int set = 0; set < 3; ++set) json["sessions"][0]["sets"][set]["trials"] = set == 1 ? 2 : 1;
    std::ofstream(protocol) << json.dump(2);
  }
  Station station(4, protocol);
  std::ostringstream out;
  std::vector<std::string> assisted;
  for (const char* code : {"P01", "P02", "P03", "P04"}) {
    RunEnroll(station.Candidate(code), out);
    if (GroupOf(station.db, code) == "assisted") assisted.push_back(code);
  }
  ASSERT_EQ(assisted.size(), 2u) << "blocks of two: one of each group per block";
  const std::string original = assisted[0];
  const std::string replayed = assisted[1];
  SessionRunOptions recorded = InProcess(station, original);
  recorded.device_samples = true;
  ASSERT_EQ(RunSession(recorded, out), 0) << out.str();
  const std::string exported = (station.dir / "export").string();
  ASSERT_EQ(RunExport(station.db, "", exported, true, "test", out), 0) << out.str();
  const std::string stem =
      exported + "/sub-" + original + "/ses-1/sub-" + original + "_ses-1_set-2_trial-1_att-1";
  ASSERT_TRUE(std::filesystem::exists(stem + "_device.csv")) << stem;

  SessionRunOptions replay = InProcess(station, replayed);
  replay.participant_model = "replay:" + stem + "_device.csv";
  ASSERT_EQ(RunSession(replay, out), 0) << out.str();

  auto set2 = [&](const std::string& code) {
    std::vector<storage::TrialRecord> trials;
    for (const storage::TrialRecord& t : TrialsOf(station.db, code)) {
      if (t.set_number == 2) trials.push_back(t);
    }
    return trials;
  };
  const std::vector<storage::TrialRecord> stored_trials = set2(original);
  const std::vector<storage::TrialRecord> replay_trials = set2(replayed);
  storage::Database db = OpenStation(station.db, "test");
  ASSERT_EQ(stored_trials.size(), 2u);
  ASSERT_EQ(stored_trials[0].assistance, "mig");
  const std::vector<storage::SampleRecord> stored = db.LoadSamples(stored_trials[0].id);
  ASSERT_EQ(stored.size(), 1800u);
  const auto rejected = std::count_if(stored.begin(), stored.end(),
                                      [](const storage::SampleRecord& x) { return !x.accepted; });
  ASSERT_GT(rejected, 20) << "the trial has rejections";
  ASSERT_LT(rejected, 1780) << "and acceptances";

  // Every parameter but the participant model (its spec and version) is the stored trial's.
  auto parameters = [](const storage::TrialRecord& trial) {
    nlohmann::json j = nlohmann::json::parse(trial.parameters_json);
    j["device"].erase("participant_model");
    j["device"].erase("participant_model_version");
    return j;
  };
  ASSERT_EQ(replay_trials.size(), 2u);
  for (const storage::TrialRecord& trial : replay_trials) {
    ASSERT_EQ(parameters(trial), parameters(stored_trials[0])) << "trial " << trial.trial_number;
    const std::vector<storage::SampleRecord> again = db.LoadSamples(trial.id);
    ASSERT_EQ(again.size(), stored.size());
    for (std::size_t k = 0; k < stored.size(); ++k) {
      ASSERT_EQ(again[k].accepted, stored[k].accepted)
          << "filter tick " << k << " of trial " << trial.trial_number;
      // Bit-identical (tolerance 0): the device used the forces at the precision it stored.
      ASSERT_EQ(again[k].u_user_m_s2, stored[k].u_user_m_s2) << "filter tick " << k;
      ASSERT_EQ(again[k].x_c_m, stored[k].x_c_m) << "filter tick " << k;
      ASSERT_EQ(again[k].theta_rad, stored[k].theta_rad) << "filter tick " << k;
    }
  }
}

}  // namespace
}  // namespace hsc::app
