// A person at the mouse, as the station sees one: `hsc session run --arm mouse` in the real
// windows under a private X server (xvfb-run -a), the pointer moved by xdotool along a scripted
// path over the participant window. The stored trials are read with SQLite directly and checked
// against the physics of the spring and of the rejection, and the participant window is captured
// with xwd while the filter refuses a push: the spring is drawn stretched.

#include <signal.h>
#include <sqlite3.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hsc/app/cli/participant_input.hpp"
#include "hsc/protocols/protocol_loader.hpp"
#include "hsc/tests/app/cli/station_fixture.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/xwd_image.hpp"
#include "hsc/ui/image.hpp"
#include "hsc/ui/offscreen_sinks.hpp"
#include "hsc/ui/palette.hpp"
#include "hsc/ui/scene_geometry.hpp"

namespace hsc::app {
namespace {

using hsc::test::ChildOptions;
using hsc::test::ChildProcess;
using hsc::test::ReadXwd;
using hsc::test::TempDir;
using hsc::test::XwdImage;
using std::chrono::milliseconds;
using std::chrono::seconds;

const std::string kHsc = HSC_BIN;
const std::string kDemoProtocol = std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json";
constexpr int kParticipantLeft = 1300;  // --participant-window 1300,0 on a 2600-wide screen
constexpr double kSpring = 200.0;       // --arm mouse:spring=200,damping=40
constexpr double kDamping = 40.0;

std::string RunHsc(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {kHsc};
  argv.insert(argv.end(), args.begin(), args.end());
  auto child = ChildProcess::Start(argv);
  const auto status = child->WaitForExit(seconds(60));
  EXPECT_TRUE(status && status->Succeeded()) << args[0] << ": " << child->Output();
  return child->Output();
}

struct Tick {
  double t_s = 0.0;
  bool accepted = false;
  double x_c = 0.0;
  double x_c_dot = 0.0;
  double force = 0.0;
};

// One stored trial's filter ticks, read with SQLite (not our storage code).
std::vector<Tick> ReadTicks(const std::string& db_path, const std::string& code, int set) {
  sqlite3* db = nullptr;
  std::vector<Tick> ticks;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(
        db,
        "SELECT s.t_s, s.accepted, s.x_c_m, s.x_c_dot_m_s, s.handle_force_n FROM samples s "
        "JOIN trials t ON t.trial_id = s.trial_id "
        "JOIN sessions n ON n.session_id = t.session_id "
        "JOIN participants p ON p.participant_id = n.participant_id "
        "WHERE p.code = ?1 AND t.set_number = ?2 AND t.attempt = 1 "
        "ORDER BY s.seq",
        -1, &stmt, nullptr);
    sqlite3_bind_text(stmt, 1, code.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(stmt, 2, set);
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      ticks.push_back({sqlite3_column_double(stmt, 0), sqlite3_column_int(stmt, 1) != 0,
                       sqlite3_column_double(stmt, 2), sqlite3_column_double(stmt, 3),
                       sqlite3_column_double(stmt, 4)});
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return ticks;
}

std::string StoredSpec(const std::string& db_path) {
  sqlite3* db = nullptr;
  std::string spec;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db,
                       "SELECT json_extract(parameters_json, '$.device.participant_model') FROM "
                       "trials ORDER BY trial_id LIMIT 1",
                       -1, &stmt, nullptr);
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
      spec = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return spec;
}

// The scene's geometry as the participant window draws the demo task.
ui::SceneGeometry DemoGeometry() {
  const protocols::Protocol protocol = protocols::LoadProtocolFile(kDemoProtocol);
  ui::DisplayConfig config;
  config.params = protocol.controller.model;
  config.track_half_length_m = protocol.task.track_half_length_m;
  return ui::MakeSceneGeometry(config);
}

// A station database with `protocol`'s study and two participants, one of each group, made
// with the hsc commands; returns the assisted one's code.
std::string MakeStation(const TempDir& dir, const std::string& db, const std::string& protocol) {
  const std::string table = (dir / "table.csv").string();
  RunHsc({"init", "--db", db});
  RunHsc({"allocation", "generate", "--protocol", protocol, "--seed", "5", "--size", "2",
          "--block-sizes", "2", "--out", table});
  RunHsc({"study", "create", "--db", db, "--protocol", protocol, "--allocation", table});
  std::string assisted;
  for (const char* code : {"P01", "P02"}) {
    const std::string out =
        RunHsc({"enroll", "--db", db, "--code", code, "--sex", "F", "--age", "30", "--handedness",
                "right", "--consent-version", "demo-consent-1.0"});
    if (out.find("group assisted") != std::string::npos) assisted = code;
  }
  return assisted;
}

// `hsc ARGS` under its own X server (xvfb-run -a, a 2600×800 desktop), with X clients (xdotool,
// xwd) for the same display; hsc is killed by its pid if the test ends before it does.
class HscUnderXvfb {
 public:
  explicit HscUnderXvfb(const std::string& hsc_args, const std::string& working_dir = {}) {
    const std::string command =
        "echo \"hsc pid $$\"; echo \"display $DISPLAY\"; echo "
        "\"xauthority $XAUTHORITY\"; " +
        (working_dir.empty() ? "" : "cd '" + working_dir + "' && ") + "exec " + kHsc + " " +
        hsc_args;
    ChildOptions sanitizer_waivers;
    sanitizer_waivers.environment = {
        "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:"
        "intercept_strndup=0",
        std::string("LSAN_OPTIONS=suppressions=") + HSC_WINDOW_LSAN_SUPPRESSIONS};
    wrapper_ = ChildProcess::Start(
        {"xvfb-run", "-a", "-s", "-screen 0 2600x800x24", "sh", "-c", command}, sanitizer_waivers);
    const auto pid_line = wrapper_->WaitForLine("hsc pid ", seconds(30));
    if (!pid_line) return;
    pid_ = static_cast<pid_t>(std::stol(pid_line->substr(pid_line->find("hsc pid ") + 8)));
    const auto display_line = wrapper_->WaitForLine("display ", seconds(30));
    const auto xauthority_line = wrapper_->WaitForLine("xauthority ", seconds(30));
    if (!display_line || !xauthority_line) return;
    x_client_.environment = {
        "DISPLAY=" + display_line->substr(display_line->find("display ") + 8),
        "XAUTHORITY=" + xauthority_line->substr(xauthority_line->find("xauthority ") + 11)};
    started_ = true;
  }
  ~HscUnderXvfb() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    wrapper_->WaitForExit(seconds(10));
  }
  HscUnderXvfb(const HscUnderXvfb&) = delete;
  HscUnderXvfb& operator=(const HscUnderXvfb&) = delete;

  bool started() const { return started_; }
  ChildProcess& hsc() { return *wrapper_; }
  const ChildOptions& x_client() const { return x_client_; }

  /// Runs an X client (xdotool, xwd) on hsc's display; whether it succeeded.
  bool X(const std::vector<std::string>& argv) {
    auto client = ChildProcess::Start(argv, x_client_);
    const auto status = client->WaitForExit(seconds(60));
    return status.has_value() && status->Succeeded();
  }
  /// Waits for the participant window (Xvfb resets, pointer and all, whenever its last client
  /// leaves: move the pointer only once the window is up).
  bool WaitForParticipantWindow() {
    return X(
        {"xdotool", "search", "--sync", "--onlyvisible", "--name", "HSC Trainer - participant"});
  }
  bool PointerAt(int x, int y) {
    return X({"xdotool", "mousemove", std::to_string(x), std::to_string(y)});
  }
  /// Waits for hsc to end by itself; its exit status (nothing after `timeout`).
  std::optional<hsc::test::ExitStatus> WaitForExit(std::chrono::milliseconds timeout) {
    auto status = wrapper_->WaitForExit(timeout);
    if (status) pid_ = 0;
    return status;
  }

 private:
  std::unique_ptr<ChildProcess> wrapper_;
  ChildOptions x_client_;
  pid_t pid_ = 0;
  bool started_ = false;
};

TEST(MouseArmConsole, ThePointerOutsideTheParticipantWindowIsShownAsPointerOut) {
  const std::optional<device::HumanInputParams> params = ParseArm("mouse:spring=150");
  ASSERT_TRUE(params.has_value());
  ParticipantInput input(*params, 10.0);
  EXPECT_EQ(input.Describe(), "mouse (150 N/m)") << "nothing read yet: no warning";
  // No window to read the pointer over, as when the pointer is on another screen.
  const ParticipantInputReading reading = input.Read(nullptr, DemoGeometry());
  EXPECT_FALSE(reading.input.present);
  EXPECT_FALSE(reading.hand_cart_m.has_value());
  EXPECT_EQ(input.Describe(), "mouse (150 N/m) - pointer out");
  EXPECT_FALSE(input.lost().has_value()) << "a pointer out is no fault: the hand let go";
  EXPECT_NE(input.DescribeInFull().find("spring 150 N/m"), std::string::npos)
      << input.DescribeInFull();
}

TEST(MouseArm, APersonAtTheMouseMovesTheCartThroughTheSpringAndARejectionHoldsIt) {
  TempDir dir{"hsc-mouse-arm"};
  const std::string db = (dir / "hsc.db").string();
  const std::string assisted = MakeStation(dir, db, app::test::ShortDemoProtocol(dir.path(), 5.0));
  ASSERT_FALSE(assisted.empty()) << "blocks of two: one of each group";

  HscUnderXvfb run("session run --db " + db + " --code " + assisted +
                   " --device inprocess --display window --arm mouse:spring=200,damping=40"
                   " --auto-start --participant-window " +
                   std::to_string(kParticipantLeft) + ",0");
  ASSERT_TRUE(run.started()) << run.hsc().Output();
  ChildProcess* hsc = &run.hsc();
  const ui::SceneGeometry geometry = DemoGeometry();
  const double k_cart = 10.0;  // demo.json's cart_per_arm
  // The pointer at a cart position (m) on the participant window's track.
  const auto pointer_at = [&](double cart_m) {
    return run.PointerAt(kParticipantLeft + ui::CartPixelX(geometry, cart_m), geometry.track_y_px);
  };

  // Set 1 (no criterion): the pointer right of the start, held; then left of it, held.
  ASSERT_TRUE(run.WaitForParticipantWindow()) << hsc->Output();
  const double right_m = 1.5;
  const double left_m = -1.0;
  ASSERT_TRUE(pointer_at(right_m));
  ASSERT_TRUE(hsc->WaitForLine("set 1 trial 1 attempt 1: running", seconds(120))) << hsc->Output();
  std::this_thread::sleep_for(milliseconds(2500));
  ASSERT_TRUE(pointer_at(left_m));
  // Set 2 (MIG applied): the pointer jumps between far right and far left, every 0.4 s, so
  // that the filter refuses pushes; the window is captured while the spring is stretched.
  ASSERT_TRUE(hsc->WaitForLine("set 2 trial 1 attempt 1: running", seconds(120))) << hsc->Output();
  const TempDir shots("hsc-mouse-shots");
  XwdImage shot;
  for (int i = 0; i < 11; ++i) {
    ASSERT_TRUE(pointer_at(i % 2 == 0 ? 3.0 : -3.0));
    if (i == 4) {
      // At once after a jump of 6 m: the cart cannot have followed far yet.
      ASSERT_TRUE(run.X({"xwd", "-name", "HSC Trainer - participant", "-out",
                         (shots / "participant.xwd").string()}));
      shot = ReadXwd(shots / "participant.xwd");
    }
    std::this_thread::sleep_for(milliseconds(400));
  }
  // Set 3: the pointer leaves the participant window (onto the other monitor) before the
  // trial starts: the hand has let go, so the spring pulls no more.
  ASSERT_TRUE(run.PointerAt(200, 300));
  const auto status = run.WaitForExit(seconds(180));
  ASSERT_TRUE(status.has_value()) << hsc->Output();
  EXPECT_TRUE(status->Succeeded()) << status->Describe() << "\n" << hsc->Output();

  // The input device and its parameters are stored with every trial.
  EXPECT_EQ(StoredSpec(db), "mouse:spring=200,damping=40");

  // Set 1: every stored force is the spring's, k·(pointer − handle) − c·v, for one of the two
  // scripted pointer places: the pointer each force implies is one of them.
  const std::vector<Tick> set1 = ReadTicks(db, assisted, 1);
  // 5 s at 60 Hz (300 periods), less the periods a loaded machine misses (counted, never stored
  // twice): under a sanitizer beside the suite's heaviest tests, up to two fifths of them (178
  // stored once). Half of them still hold both pointer places many times over.
  constexpr std::size_t kFewestPeriods = 150;
  ASSERT_GT(set1.size(), kFewestPeriods);
  int at_right = 0;
  int at_left = 0;
  for (std::size_t k = 0; k < set1.size(); ++k) {
    const Tick& t = set1[k];
    EXPECT_TRUE(t.accepted) << "tick " << k << ": no criterion in set 1";
    const double handle = t.x_c / k_cart;
    const double implied = handle + (t.force + kDamping * t.x_c_dot / k_cart) / kSpring;
    at_right += std::abs(implied - right_m / k_cart) < 0.004 ? 1 : 0;
    at_left += std::abs(implied - left_m / k_cart) < 0.004 ? 1 : 0;
  }
  EXPECT_GT(at_right, 60) << "ticks pulled towards the right pointer";
  EXPECT_GT(at_left, 60) << "ticks pulled towards the left pointer";
  // Nearly every force: a period whose ticks straddle a pointer jump, or whose device ticks came
  // late, mixes the two.
  EXPECT_GT(at_right + at_left, 0.9 * static_cast<double>(set1.size()))
      << "nearly every force is the spring's";
  // The cart followed the pointer: it settles at the left pointer by the trial's end.
  EXPECT_NEAR(set1.back().x_c, left_m, 0.1);
  double rightmost = -1e9;
  for (const Tick& t : set1) rightmost = std::max(rightmost, t.x_c);
  EXPECT_GT(rightmost, 0.8 * right_m) << "it went right first";

  // Set 2: while two periods in a row are refused, the cart keeps its velocity (it does not
  // follow the pointer) although the stretched spring pulls. In a row: the three stored periods
  // a period apart (a period a loaded machine missed is not stored, and its decision may have
  // been an accept).
  const std::vector<Tick> set2 = ReadTicks(db, assisted, 2);
  ASSERT_GT(set2.size(), kFewestPeriods);
  const auto next_period = [](const Tick& a, const Tick& b) {
    return std::abs(b.t_s - a.t_s - 1.0 / 60.0) < 0.5 / 60.0;
  };
  int held = 0;
  int pulling = 0;
  for (std::size_t k = 1; k + 1 < set2.size(); ++k) {
    if (set2[k - 1].accepted || set2[k].accepted) continue;
    if (!next_period(set2[k - 1], set2[k]) || !next_period(set2[k], set2[k + 1])) continue;
    ++held;
    EXPECT_NEAR(set2[k + 1].x_c_dot, set2[k].x_c_dot, 1e-9) << "tick " << k;
    pulling += std::abs(set2[k].force) > 2.0 ? 1 : 0;
  }
  EXPECT_GT(held, 5) << "the filter refused pushes";
  EXPECT_GT(pulling, 3) << "with the spring stretched";

  // Set 3, the pointer outside the window: no force beyond the sensor's noise.
  const std::vector<Tick> set3 = ReadTicks(db, assisted, 3);
  ASSERT_GT(set3.size(), kFewestPeriods);
  double strongest = 0.0;
  for (const Tick& t : set3) strongest = std::max(strongest, std::abs(t.force));
  EXPECT_LT(strongest, 0.5) << "N: the hand let go when the pointer left the window";

  // The screenshot: the spring is drawn (magenta, below the track) between the cart and the
  // hand. Kept beside the build for a person to look at.
  ASSERT_EQ(shot.width, 1280);
  ASSERT_EQ(shot.height, 720);
  ui::Image image(shot.width, shot.height);
  std::copy(shot.bgr.begin(), shot.bgr.end(), image.data());
  ui::WritePng(image, std::filesystem::path(HSC_TEST_OUTPUT_DIR) / "mouse-arm-spring.png");
  int spring_pixels = 0;
  int spring_left = shot.width;
  int spring_right = -1;
  for (int y = geometry.track_y_px; y < shot.height; ++y) {
    for (int x = 0; x < shot.width; ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * shot.width + x);
      const ui::Bgr c{shot.bgr[i], shot.bgr[i + 1], shot.bgr[i + 2]};
      if (c.b == ui::palette::kSpring.b && c.g == ui::palette::kSpring.g &&
          c.r == ui::palette::kSpring.r) {
        ++spring_pixels;
        spring_left = std::min(spring_left, x);
        spring_right = std::max(spring_right, x);
      }
    }
  }
  EXPECT_GT(spring_pixels, 200);
  EXPECT_GT(spring_right - spring_left, 100) << "stretched between the cart and the hand";
}

// The same person over DDS as on the robot: the session starts its own nact3d-device
// (--spawn-device, the UDP-loopback test profile, a domain of its own), the pointer goes to the
// device process on its topic, and the stored forces are still the spring's towards it.
TEST(MouseArm, OverDdsTheDeviceProcessGetsThePointerAndTheSessionIsStored) {
  TempDir dir{"hsc-mouse-dds"};
  const std::string db = (dir / "hsc.db").string();
  const std::string assisted = MakeStation(dir, db, app::test::ShortDemoProtocol(dir.path(), 3.0));
  ASSERT_FALSE(assisted.empty());
  const hsc::test::DomainLease domain;
  HscUnderXvfb run("session run --db " + db + " --code " + assisted +
                   " --device dds --spawn-device --domain " + std::to_string(domain.id()) +
                   " --profile " + hsc::test::TestDdsProfile().xml_file +
                   " --liveliness-lease-ms 500 --display window"
                   " --arm mouse:spring=200,damping=40 --auto-start --confirm-enable"
                   " --participant-window " +
                   std::to_string(kParticipantLeft) + ",0");
  ASSERT_TRUE(run.started()) << run.hsc().Output();
  ASSERT_TRUE(run.WaitForParticipantWindow()) << run.hsc().Output();
  const ui::SceneGeometry geometry = DemoGeometry();
  const double right_m = 1.5;
  ASSERT_TRUE(
      run.PointerAt(kParticipantLeft + ui::CartPixelX(geometry, right_m), geometry.track_y_px));
  const auto status = run.WaitForExit(seconds(180));
  ASSERT_TRUE(status.has_value()) << run.hsc().Output();
  EXPECT_TRUE(status->Succeeded()) << status->Describe() << "\n" << run.hsc().Output();
  const std::string output = run.hsc().Output();
  EXPECT_NE(output.find("started nact3d-device (pid "), std::string::npos) << output;
  EXPECT_NE(output.find("nact3d-device stopped"), std::string::npos) << output;
  EXPECT_EQ(StoredSpec(db), "mouse:spring=200,damping=40");

  // Set 1: the forces the device process measured are the spring's towards the pointer, and
  // the cart went there.
  const std::vector<Tick> set1 = ReadTicks(db, assisted, 1);
  ASSERT_GT(set1.size(), 120u) << "3 s at 60 Hz, less what a loaded machine misses";
  const double k_cart = 10.0;
  int at_pointer = 0;
  for (const Tick& t : set1) {
    const double implied = t.x_c / k_cart + (t.force + kDamping * t.x_c_dot / k_cart) / kSpring;
    at_pointer += std::abs(implied - right_m / k_cart) < 0.004 ? 1 : 0;
  }
  EXPECT_GT(at_pointer, 0.9 * static_cast<double>(set1.size()))
      << "nearly every force the spring's";
  EXPECT_NEAR(set1.back().x_c, right_m, 0.1);
  EXPECT_FALSE(ReadTicks(db, assisted, 3).empty()) << "the whole session ran";
}

// `hsc play`: a newcomer's one practice trial of the demo protocol in a window, stored nowhere.
TEST(Play, ANewcomerPlaysOnePracticeTrialWithTheMouseAndNothingIsStored) {
  TempDir dir{"hsc-play"};
  const std::string protocol = app::test::ShortDemoProtocol(dir.path(), 3.0);
  const std::filesystem::path cwd = dir / "cwd";
  std::filesystem::create_directories(cwd);
  HscUnderXvfb run("play --arm mouse --protocol " + protocol + " --participant-window " +
                       std::to_string(kParticipantLeft) + ",0",
                   cwd.string());
  ASSERT_TRUE(run.started()) << run.hsc().Output();
  ASSERT_TRUE(run.WaitForParticipantWindow()) << run.hsc().Output();
  const ui::SceneGeometry geometry = DemoGeometry();
  ASSERT_TRUE(run.PointerAt(kParticipantLeft + ui::CartPixelX(geometry, 1.0), geometry.track_y_px));
  const auto status = run.WaitForExit(seconds(120));
  ASSERT_TRUE(status.has_value()) << run.hsc().Output();
  EXPECT_TRUE(status->Succeeded()) << status->Describe() << "\n" << run.hsc().Output();
  const std::string output = run.hsc().Output();
  EXPECT_NE(output.find("practice trial (3 s, nothing stored) with mouse over the participant "
                        "window (spring 200 N/m"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("practice trial done: "), std::string::npos) << output;
  EXPECT_TRUE(std::filesystem::is_empty(cwd)) << "nothing written where it ran";
}

}  // namespace
}  // namespace hsc::app
