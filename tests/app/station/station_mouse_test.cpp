// A person at the mouse at the station (run by CTest under xvfb-run): the real station window on
// an X server, the mouse chosen as who is at the handle, and the pointer moved by xdotool over the
// participant's window as a hand would move it; the stored trial carries the pushes, first to
// the right, then to the left. A screenshot of the X screen is kept beside the test.

#include <gtest/gtest.h>

#include <QGuiApplication>
#include <QImage>
#include <QPixmap>
#include <QScreen>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hsc/app/cli/participant_input.hpp"
#include "hsc/app/station/participant_window.hpp"
#include "hsc/app/station/session_page.hpp"
#include "hsc/device/human_input.hpp"
#include "hsc/tests/app/station/station_driver.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/ui/palette.hpp"

namespace hsc::app::station {
namespace {

using test::Text;
using test::WaitFor;

const std::filesystem::path kOut = std::filesystem::path(HSC_TEST_OUTPUT_DIR) / "station-screens";

// Moves the X pointer to (x, y) on the screen with xdotool, as a hand on the mouse would; the
// window's events meanwhile are handled once it returns.
bool PointerTo(const QPoint& at) {
  auto xdotool = hsc::test::ChildProcess::Start(
      {"xdotool", "mousemove", std::to_string(at.x()), std::to_string(at.y())});
  const auto status = xdotool->WaitForExit(std::chrono::seconds(20));
  return status.has_value() && status->Succeeded();
}

// Processes the window's events for `ms` milliseconds.
void Spend(int ms) {
  QElapsedTimer spent;
  spent.start();
  WaitFor([&] { return spent.elapsed() >= ms; });
}

// Pixels of the spring's colour in a participant frame (ui::palette::kSpring).
int SpringPixels(const QImage& frame) {
  const ui::Bgr spring = ui::palette::kSpring;
  int pixels = 0;
  for (int y = 0; y < frame.height(); ++y) {
    for (int x = 0; x < frame.width(); ++x) {
      const QRgb c = frame.pixel(x, y);
      pixels += qRed(c) == spring.r && qGreen(c) == spring.g && qBlue(c) == spring.b ? 1 : 0;
    }
  }
  return pixels;
}

TEST(StationMouse, APersonsMouseOverTheParticipantWindowPushesTheStoredCartRightThenLeft) {
  ASSERT_EQ(QGuiApplication::platformName(), "xcb") << "run under xvfb-run";
  const hsc::test::TempDir protocol_dir("hsc-station-mouse");
  test::StationOnATempDatabase opened({"P01"}, {"", "therapist", "", {}},
                                      app::test::ShortDemoProtocol(protocol_dir.path(), 4.0));
  StationWindow& window = opened.window;
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  // The hand off the participant's window until the trial: the set-up zeroes the sensor with the
  // arm relaxed.
  ASSERT_TRUE(PointerTo({2, 2}));
  ASSERT_TRUE(test::BeginWithAPersonAtTheHandle(window, "mouse", "realtime"))
      << Text(window, "session_error").toStdString();
  ParticipantWindow& participant = window.session_page().participant_window();
  participant.move(420, 240);
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&participant));
  ASSERT_TRUE(WaitFor([&] { return Text(window, "live_state") == "TRIAL RUNNING"; }))
      << Text(window, "session_error").toStdString();

  // Three quarters of the way across the participant's window, then a quarter: right of the
  // cart's start, then left of it.
  const auto across = [&](double fraction) {
    return participant.mapToGlobal(
        QPoint(static_cast<int>(participant.width() * fraction), participant.height() / 2));
  };
  ASSERT_TRUE(PointerTo(across(0.75)));
  ASSERT_TRUE(WaitFor([&] { return participant.Pointer().has_value(); }, 5000))
      << "the window sees the X pointer over the frame";
  EXPECT_GT(participant.Pointer()->x, participant.frame().width() / 2);
  Spend(1500);
  ASSERT_TRUE(PointerTo(across(0.25)));
  Spend(700);
  // What the screen shows now (the station and the participant's window, a spring stretched to
  // the hand), kept for a person to look at.
  std::filesystem::create_directories(kOut);
  const QPixmap screen = QGuiApplication::primaryScreen()->grabWindow(0);
  screen.save(QString::fromStdString((kOut / "mouse-screen.png").string()));
  const QImage frame = participant.frame();
  frame.save(QString::fromStdString((kOut / "mouse-participant.png").string()));
  const bool in_trial = Text(window, "live_state") == "TRIAL RUNNING";
  EXPECT_TRUE(Text(window, "live_device").contains("Input: mouse (200 N/m)"))
      << Text(window, "live_device").toStdString();
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  EXPECT_TRUE(Text(window, "session_error").isEmpty())
      << Text(window, "session_error").toStdString();
  if (in_trial) {
    EXPECT_GT(SpringPixels(frame), 100) << "the spring is drawn to the hand";
  }

  // The database: every trial with the mouse as its participant; set 1's trial pushed right
  // first (the pointer right of the cart), then left, and the cart followed.
  const auto sessions = test::SessionsOf(opened.station.db, "P01");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].status, storage::SessionStatus::kComplete);
  const auto attempts = test::TrialsOf(opened.station.db, sessions[0].id);
  const auto trials = test::CompletedAfterWatchdogRetries(attempts);
  ASSERT_EQ(trials.size(), 3u) << test::Describe(attempts);
  for (std::size_t i = 0; i < trials.size(); ++i) {
    EXPECT_EQ(trials[i].set_number, static_cast<int>(i) + 1) << test::Describe(attempts);
  }
  const std::optional<device::HumanInputParams> mouse = ParseArm("mouse");
  ASSERT_TRUE(mouse);
  for (const storage::TrialRecord& t : attempts) {
    const nlohmann::json parameters = nlohmann::json::parse(t.parameters_json);
    EXPECT_EQ(parameters.at("device").at("participant_model"), device::HumanInputSpec(*mouse));
  }
  storage::Database db = OpenStation(opened.station.db, "test");
  // The first attempt is the one the pointer moved in. When the watchdog aborted it (checked
  // above: nothing else may end an attempt), its retry started after the moves, and what the
  // pointer did cannot be judged from either.
  if (attempts.front().status != core::TrialStatus::kComplete) {
    GTEST_SKIP() << "the trial the pointer moved in was aborted by the device's watchdog: the "
                    "machine stopped a CPU for about 100 ms (app/README.md, \"Real time under "
                    "load\"); the pushes cannot be judged"
                 << test::Describe(attempts);
  }
  const std::vector<storage::SampleRecord> samples = db.LoadSamples(attempts.front().id);
  // 4 s at 60 Hz, less what a loaded machine misses.
  ASSERT_GT(samples.size(), 150u);
  double first_push_n = 0.0;
  int right = 0;
  int left = 0;
  double rightmost_m = 0.0;
  for (const storage::SampleRecord& s : samples) {
    if (first_push_n == 0.0 && std::abs(s.handle_force_n) > 1.0) first_push_n = s.handle_force_n;
    right += s.handle_force_n > 1.0 ? 1 : 0;
    left += s.handle_force_n < -1.0 ? 1 : 0;
    rightmost_m = std::max(rightmost_m, s.x_c_m);
  }
  EXPECT_GT(first_push_n, 1.0) << "the first push is to the right";
  EXPECT_GT(right, 20) << "ticks pushed right";
  EXPECT_GT(left, 10) << "ticks pushed left";
  EXPECT_GT(rightmost_m, 0.2) << "the cart went right";
  EXPECT_LT(samples.back().x_c_m, rightmost_m - 0.2) << "then back left";
}

}  // namespace
}  // namespace hsc::app::station
