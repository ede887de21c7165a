// The station's Session screen against what a clinic meets: a real nact3d-device over DDS (the
// UDP-loopback test profile, a domain of this test's own), the set-up the device acknowledged,
// the device lost mid-trial, a disk that fills up. Driven through the window on the offscreen
// platform and checked in the database afterwards.

#include "hsc/app/station/session_page.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <QComboBox>
#include <QMouseEvent>
#include <QPlainTextEdit>
#include <QTableWidget>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "hsc/app/cli/participant_input.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/cli/station_commands.hpp"
#include "hsc/app/station/participant_window.hpp"
#include "hsc/device/human_input.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/tests/app/cli/station_fixture.hpp"
#include "hsc/tests/app/station/station_driver.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"
#include "hsc/tests/support/small_file_system.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/ui/virtual_pad.hpp"

namespace hsc::app::station {
namespace {

using test::Answers;
using test::Choose;
using test::Click;
using test::Find;
using test::SessionsOf;
using test::Text;
using test::TrialsOf;
using test::Type;
using test::WaitFor;

// A lease long enough for a loaded machine (and a sanitizer build), as the DDS command tests'.
constexpr int kLeaseMs = 500;

StationOptions Options(const std::string& db = {}) {
  StationOptions options{db, "therapist", "station-1", {}};
  options.device.liveliness_lease_ms = kLeaseMs;
  return options;
}

// The form for a lockstep session against a local nact3d-device over DDS on `domain`, with the
// test profile and a synthetic participant.
void LocalDeviceOverDds(StationWindow& window, int domain) {
  Choose(window, "session_device", "dds");
  Find<QCheckBox>(window, "session_spawn_device")->setChecked(true);
  Find<QSpinBox>(window, "session_domain")->setValue(domain);
  Type(window, "session_profile", QString::fromStdString(hsc::test::TestDdsProfile().xml_file));
  Choose(window, "session_clock", "lockstep");
  Type(window, "session_participant_model", "synthetic:skill=0.5,seed=3");
}

// The line the session printed that starts with `prefix`, the last one; empty when none.
QString LastLogLine(StationWindow& window, const QString& prefix) {
  const QStringList lines = Find<QPlainTextEdit>(window, "session_log")->toPlainText().split('\n');
  for (auto line = lines.rbegin(); line != lines.rend(); ++line) {
    if (line->startsWith(prefix)) return *line;
  }
  return {};
}

// The pid of the nact3d-device the session started, from its "started nact3d-device (pid N"
// line; 0 before it.
pid_t SpawnedDevicePid(StationWindow& window) {
  const QString line = LastLogLine(window, "started nact3d-device (pid ");
  if (line.isEmpty()) return 0;
  return line.mid(27).section(',', 0, 0).toInt();
}

TEST(SessionPage, ASessionOverDdsWithALocalDeviceShowsTheSetUpTheDeviceAcknowledged) {
  const hsc::test::DomainLease domain;
  test::StationOnATempDatabase opened({"P01"}, Options());
  StationWindow& window = opened.window;
  const app::test::Station& station = opened.station;
  window.session_page().Select("P01", false);
  LocalDeviceOverDds(window, domain.id());
  // Set-up values other than the defaults, so that what is shown is what was sent back. This
  // shoulder reaches |x| <= 0.487 m: the default limits (+-0.5 m) do not fit it, these do; the
  // device takes the pair together, never the shoulder against the old limits.
  Find<QDoubleSpinBox>(window, "session_arm_mass")->setValue(2.5);
  Find<QDoubleSpinBox>(window, "session_inertia")->setValue(1.5);
  Type(window, "session_shoulder", "0,-0.35,0");
  Type(window, "session_limits", "-0.4,0.45");
  Find<QCheckBox>(window, "session_unattended")->setChecked(true);
  Click(window, "session_start");
  ASSERT_TRUE(window.session_page().running()) << Text(window, "session_error").toStdString();
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  const QString log = Find<QPlainTextEdit>(window, "session_log")->toPlainText();
  EXPECT_TRUE(Text(window, "session_error").isEmpty())
      << Text(window, "session_error").toStdString() << "\n"
      << log.toStdString();
  EXPECT_GT(SpawnedDevicePid(window), 0) << log.toStdString();
  EXPECT_TRUE(log.contains("nact3d-device stopped")) << log.toStdString();

  const auto sessions = SessionsOf(station.db, "P01");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].status, storage::SessionStatus::kComplete);
  const storage::SessionSetup& stored = sessions[0].setup;
  const nlohmann::json extra = nlohmann::json::parse(stored.extra_json);
  EXPECT_EQ(extra.at("device"), "dds");
  // What the window shows is what the device reported, as stored with the session.
  DeviceSetup acknowledged;
  acknowledged.arm_mass_kg = stored.arm_mass_kg.value();
  acknowledged.inertia_kg = extra.at("inertia_kg").get<double>();
  acknowledged.shoulder_m = {stored.shoulder_x_m.value(), stored.shoulder_y_m.value(),
                             stored.shoulder_z_m.value()};
  acknowledged.limits.x_min_m = stored.limit_left_m.value();
  acknowledged.limits.x_max_m = stored.limit_right_m.value();
  const QString shown = Text(window, "live_acknowledged");
  EXPECT_EQ(shown.toStdString(), AcknowledgedSetupText(acknowledged));
  EXPECT_TRUE(shown.contains("arm mass 2.5 kg, inertia 1.5 kg")) << shown.toStdString();
  EXPECT_TRUE(shown.contains("shoulder (0, -0.35, 0) m, limits -0.4 .. 0.45 m"))
      << shown.toStdString();

  int complete = 0;
  for (const storage::TrialRecord& t : TrialsOf(station.db, sessions[0].id)) {
    complete += t.status == core::TrialStatus::kComplete ? 1 : 0;
    const nlohmann::json parameters = nlohmann::json::parse(t.parameters_json);
    EXPECT_EQ(parameters.at("device").at("participant_model"), "synthetic:skill=0.5,seed=3");
  }
  EXPECT_EQ(complete, 9);
}

TEST(SessionPageFaults,
     ADeviceKilledMidTrialIsShownAsTheCommandLineReportsItAndNothingStoredIsLost) {
  const hsc::test::DomainLease domain;
  test::StationOnATempDatabase opened({"P01"}, Options());
  StationWindow& window = opened.window;
  const app::test::Station& station = opened.station;
  Answers& answers = opened.answers;
  window.session_page().Select("P01", false);
  LocalDeviceOverDds(window, domain.id());
  // At the console's keys (a scripted session would end itself on the loss): Space for each
  // set-up step and the start; the device is killed by its pid once a trial runs.
  Click(window, "session_start");
  pid_t device = 0;
  QString last;
  ASSERT_TRUE(WaitFor([&] {
    if (!window.session_page().running()) return true;
    const QString state = Text(window, "live_state");
    const QString moment = state + Text(window, "live_setup");
    if (state == "TRIAL RUNNING") {
      device = SpawnedDevicePid(window);
      return true;
    }
    if (moment != last && (state == "READY" || Text(window, "live_setup").contains("Space"))) {
      window.session_page().PressKey(' ');
    }
    last = moment;
    return false;
  })) << Text(window, "session_error").toStdString();
  ASSERT_GT(device, 0) << Text(window, "session_error").toStdString();
  ASSERT_EQ(kill(device, SIGKILL), 0);

  // The live view says it in the words `hsc session run` prints after "runner: ".
  ASSERT_TRUE(
      WaitFor([&] { return Text(window, "live_message").startsWith("device lost"); }, 60000))
      << Text(window, "live_message").toStdString();
  const QString printed = LastLogLine(window, "runner: device lost");
  ASSERT_FALSE(printed.isEmpty());
  EXPECT_EQ(Text(window, "live_message"), printed.mid(8));
  ASSERT_TRUE(WaitFor([&] { return Text(window, "live_state").startsWith("FAULT"); }, 60000))
      << Text(window, "live_state").toStdString();
  EXPECT_TRUE(window.session_page().running()) << "it waits for the device or the operator";

  // The operator ends the session (asked, yes); it stays due.
  answers.questions.clear();
  window.session_page().PressKey('q');
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  ASSERT_EQ(answers.questions.size(), 1u)
      << Text(window, "live_state").toStdString() << "|"
      << Text(window, "live_message").toStdString() << "\n"
      << Find<QPlainTextEdit>(window, "session_log")->toPlainText().toStdString();
  EXPECT_TRUE(Text(window, "session_error").contains("ended early"))
      << Text(window, "session_error").toStdString();
  const auto sessions = SessionsOf(station.db, "P01");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].status, storage::SessionStatus::kIncomplete);
  const auto trials = TrialsOf(station.db, sessions[0].id);
  ASSERT_FALSE(trials.empty());
  int lost = 0;
  for (const storage::TrialRecord& t : trials) {
    EXPECT_NE(t.status, core::TrialStatus::kRunning) << "every trial's end is written";
    if (t.status == core::TrialStatus::kAborted) {
      lost += t.status_reason.find("device lost") != std::string::npos ? 1 : 0;
    }
  }
  EXPECT_LE(lost, 1) << "at most the trial that ran when the device went";
  storage::Database db = OpenStation(station.db, "test");
  for (const storage::TrialRecord& t : trials) {
    if (t.status == core::TrialStatus::kComplete) {
      EXPECT_EQ(db.LoadSamples(t.id).size(), 1800u) << "a complete trial keeps every sample";
    }
  }
}

// The participant's mouse on the station's participant window (`--arm mouse`): the choice on
// the form reaches the device and each stored trial's parameters, and the handle follows the
// pointer (held right of the centre, the cart is stored right of it).
TEST(SessionPage, AParticipantsMouseOverTheParticipantWindowMovesTheArmAndIsStoredWithEachTrial) {
  test::StationOnATempDatabase opened({"P01"}, Options());
  StationWindow& window = opened.window;
  const app::test::Station& station = opened.station;
  ASSERT_TRUE(test::BeginWithAPersonAtTheHandle(window, "mouse", "lockstep"))
      << Text(window, "session_error").toStdString();
  ParticipantWindow& participant = window.session_page().participant_window();
  ASSERT_TRUE(WaitFor([&] { return !participant.frame().isNull(); }));
  // Three quarters of the way across the window, at mid height: right of the track's centre.
  const QPoint right(participant.width() * 3 / 4, participant.height() / 2);
  QTest::mouseMove(&participant, right);
  QMouseEvent move(QEvent::MouseMove, right, Qt::NoButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(&participant, &move);
  ASSERT_TRUE(participant.Pointer().has_value()) << "the pointer is over the frame";
  EXPECT_GT(participant.Pointer()->x, participant.frame().width() / 2);
  ASSERT_TRUE(WaitFor([&] { return Text(window, "live_device").contains("Input: mouse ("); }))
      << Text(window, "live_device").toStdString();
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  EXPECT_TRUE(Text(window, "session_error").isEmpty())
      << Text(window, "session_error").toStdString();

  const auto sessions = SessionsOf(station.db, "P01");
  ASSERT_EQ(sessions.size(), 1u);
  const std::optional<device::HumanInputParams> mouse = ParseArm("mouse");
  ASSERT_TRUE(mouse);
  storage::Database db = OpenStation(station.db, "test");
  const auto trials = db.ListTrialsOfSession(sessions[0].id);
  ASSERT_FALSE(trials.empty());
  for (const storage::TrialRecord& t : trials) {
    const nlohmann::json parameters = nlohmann::json::parse(t.parameters_json);
    EXPECT_EQ(parameters.at("device").at("participant_model"), device::HumanInputSpec(*mouse));
  }
  const std::vector<storage::SampleRecord> samples = db.LoadSamples(trials.back().id);
  ASSERT_FALSE(samples.empty());
  int right_of_centre = 0;
  for (const storage::SampleRecord& sample : samples) right_of_centre += sample.x_c_m > 0 ? 1 : 0;
  EXPECT_GT(right_of_centre, static_cast<int>(samples.size()) / 2)
      << "of " << samples.size() << " samples, the last at x_c " << samples.back().x_c_m;
}

// A participant's gamepad (`--arm gamepad`), chosen on the form: SDL's virtual pad, its stick
// held right once the first trial runs (not before: the set-up's zeroing would take the push for
// the sensor's offset), drives the simulated arm; every trial stores the pad as its participant,
// and the last trial's every tick the pad's push to the right. In real time (a short protocol), so
// that the last trial starts well after the window saw the first (a lockstep session outruns the
// window on a loaded machine).
TEST(SessionPage, AGamepadChosenOnTheFormPushesTheArmAndIsStoredWithEachTrial) {
  ui::test::VirtualPad pad;
  const hsc::test::TempDir protocol_dir("hsc-station-pad");
  test::StationOnATempDatabase opened({"P01"}, Options(),
                                      app::test::ShortDemoProtocol(protocol_dir.path(), 3.0));
  StationWindow& window = opened.window;
  ASSERT_TRUE(test::BeginWithAPersonAtTheHandle(window, "gamepad", "realtime"))
      << Text(window, "session_error").toStdString();
  ASSERT_TRUE(WaitFor([&] { return Text(window, "live_state") == "TRIAL RUNNING"; }))
      << Text(window, "session_error").toStdString();
  constexpr Sint16 kStick = 16384;  // half way to the right
  pad.SetLeftX(kStick);
  EXPECT_TRUE(
      WaitFor([&] { return Text(window, "live_device").contains("Input: gamepad (12 N)"); }, 10000))
      << Text(window, "live_device").toStdString();
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  EXPECT_TRUE(Text(window, "session_error").isEmpty())
      << Text(window, "session_error").toStdString();

  const auto sessions = SessionsOf(opened.station.db, "P01");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].status, storage::SessionStatus::kComplete);
  const auto attempts = TrialsOf(opened.station.db, sessions[0].id);
  const auto trials = test::CompletedAfterWatchdogRetries(attempts);
  ASSERT_EQ(trials.size(), 3u) << test::Describe(attempts);
  for (std::size_t i = 0; i < trials.size(); ++i) {
    EXPECT_EQ(trials[i].set_number, static_cast<int>(i) + 1) << test::Describe(attempts);
  }
  const std::optional<device::HumanInputParams> gamepad = ParseArm("gamepad");
  ASSERT_TRUE(gamepad);
  for (const storage::TrialRecord& t : attempts) {
    const nlohmann::json parameters = nlohmann::json::parse(t.parameters_json);
    EXPECT_EQ(parameters.at("device").at("participant_model"), device::HumanInputSpec(*gamepad));
  }
  // The pad's push, by the spec's own arithmetic: past the 0.1 dead zone, scaled to 12 N at
  // full deflection.
  const double axis = kStick / 32767.0;
  const double expected_n = (axis - gamepad->dead_zone) / (1.0 - gamepad->dead_zone) * 12.0;
  storage::Database db = OpenStation(opened.station.db, "test");
  const std::vector<storage::SampleRecord> samples = db.LoadSamples(trials.back().id);
  ASSERT_GT(samples.size(), 120u) << "3 s at 60 Hz, less what a loaded machine misses";
  int pushed = 0;
  for (const storage::SampleRecord& sample : samples) {
    // Within five times the simulated sensor's noise (sigma 0.05 N).
    pushed += std::abs(sample.handle_force_n - expected_n) < 0.25 && sample.u_user_m_s2 > 0 ? 1 : 0;
  }
  EXPECT_GT(pushed, 0.95 * static_cast<double>(samples.size()))
      << "of " << samples.size() << " ticks; the first " << samples.front().handle_force_n
      << " N, expected " << expected_n << " N";
}

// A station database of the demo study with P01 enrolled, in `dir`.
std::string StationIn(const std::filesystem::path& dir) {
  std::ostringstream out;
  const std::string db = (dir / "hsc.db").string();
  RunInit(db, out);
  RunAllocationGenerate(app::test::DemoAllocation(7, (dir / "table.csv").string()), out);
  StudyCreateOptions study;
  study.db_path = db;
  study.protocol_path = app::test::DemoProtocol();
  study.allocation_path = (dir / "table.csv").string();
  RunStudyCreate(study, out);
  EnrollOptions p01;
  p01.db_path = db;
  p01.code = "P01";
  p01.sex = "F";
  p01.age = 30;
  p01.handedness = "right";
  p01.consent_version = "demo-consent-1.0";
  RunEnroll(p01, out);
  return db;
}

TEST(SessionPageFaults,
     AFullDiskIsShownAsTheCommandLineReportsItAndTheSessionResumesOnceThereIsRoom) {
  if (const auto why = hsc::test::SmallFileSystem::Unavailable()) GTEST_SKIP() << *why;
  hsc::test::SmallFileSystem disk(96u << 20);
  const std::string db = StationIn(disk.path());
  Answers answers;
  // Paced (test::FollowableLockstep's speed), so the disk fills while the session still runs.
  StationOptions options = Options(db);
  options.device.lockstep_speed = test::FollowableLockstep().device.lockstep_speed;
  StationWindow window(options, answers.Dialogs());
  window.show();
  window.session_page().Select("P01", false);
  test::SimulatedLockstep(window, "synthetic:skill=0.5,seed=3");
  Find<QCheckBox>(window, "session_unattended")->setChecked(true);
  Click(window, "session_start");
  ASSERT_TRUE(WaitFor([&] { return Text(window, "live_state") == "TRIAL RUNNING"; }));
  disk.Fill("filler");
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  // In a trial ("storage: …" as the writer failed) or before the next ("storage: only … MiB
  // free"): as `hsc session run` prints it after "runner: ".
  const QString printed = LastLogLine(window, "runner: storage: ");
  ASSERT_FALSE(printed.isEmpty())
      << Find<QPlainTextEdit>(window, "session_log")->toPlainText().toStdString();
  EXPECT_EQ(Text(window, "live_message"), printed.mid(8));
  const QString error = Text(window, "session_error");
  EXPECT_TRUE(error.contains("free disk space") || error.contains("ended early"))
      << error.toStdString();

  // Room again: Today resumes it, and each planned trial ends up stored complete once.
  std::filesystem::remove(disk / "filler");
  window.Refresh();
  auto* today = Find<QTableWidget>(window, "today_table");
  ASSERT_EQ(today->rowCount(), 1);
  today->selectRow(0);
  Click(window, "today_run");
  Find<QCheckBox>(window, "session_unattended")->setChecked(true);
  Click(window, "session_start");
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  EXPECT_TRUE(Text(window, "session_error").isEmpty())
      << Text(window, "session_error").toStdString();
  std::set<std::pair<int, int>> stored;
  int complete = 0;
  for (const storage::SessionRecord& session : SessionsOf(db, "P01")) {
    for (const storage::TrialRecord& t : TrialsOf(db, session.id)) {
      if (t.status != core::TrialStatus::kComplete) continue;
      ++complete;
      stored.insert({t.set_number, t.trial_number});
    }
  }
  EXPECT_EQ(complete, 9);
  EXPECT_EQ(stored.size(), 9u) << "each trial stored once";
}

}  // namespace
}  // namespace hsc::app::station
