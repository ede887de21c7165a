#include "hsc/ui/window_sink.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "colour_search.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/xwd_image.hpp"
#include "hsc/ui/palette.hpp"
#include "hsc/ui/scene_geometry.hpp"

namespace hsc::ui {
namespace {

using namespace std::chrono_literals;
using hsc::test::ChildOptions;
using hsc::test::ChildProcess;
using hsc::test::ReadXwd;
using hsc::test::XwdImage;

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(WindowSink, WithoutDisplayThrowsAClearMessageInsteadOfAborting) {
  ::unsetenv("QT_QPA_PLATFORM");
  ::unsetenv("DISPLAY");
  const std::string m = Message([] { WindowSink sink("HSC participant"); });
  EXPECT_NE(m.find("cannot open window 'HSC participant'"), std::string::npos) << m;
  EXPECT_NE(m.find("DISPLAY is not set"), std::string::npos) << m;
  EXPECT_NE(m.find("offscreen"), std::string::npos) << m;
}

TEST(WindowSink, UnreachableOrMalformedDisplayIsReportedByValue) {
  ::unsetenv("QT_QPA_PLATFORM");
  int n = 90;
  while (n < 200 && std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(n))) ++n;
  const std::string value = ":" + std::to_string(n);
  ::setenv("DISPLAY", value.c_str(), 1);
  const std::optional<std::string> problem = XDisplayProblem();
  ASSERT_TRUE(problem.has_value());
  EXPECT_NE(problem->find("cannot connect to X display DISPLAY='" + value + "'"), std::string::npos)
      << *problem;
  EXPECT_NE(Message([] { WindowSink sink("console"); }).find("cannot connect"), std::string::npos);
  ::setenv("DISPLAY", "nonsense", 1);
  ASSERT_TRUE(XDisplayProblem().has_value());
  EXPECT_NE(XDisplayProblem()->find("DISPLAY='nonsense' is not of the form"), std::string::npos);
}

TEST(WindowSink, ProgramWithoutDisplayExitsWithTheMessage) {
  ChildOptions options;
  options.environment = {"DISPLAY=", "QT_QPA_PLATFORM="};
  auto child = ChildProcess::Start({HSC_UI_WINDOW_PROBE, "--seconds", "2"}, options);
  const auto status = child->WaitForExit(20s);
  ASSERT_TRUE(status.has_value()) << child->Output();
  EXPECT_TRUE(status->exited) << status->Describe() << "\n" << child->Output();
  EXPECT_EQ(status->code, 2) << child->Output();
  EXPECT_EQ(child->CountLines("error: cannot open window 'HSC probe participant': no X display"), 1)
      << child->Output();
}

// Runs the probe under a private Xvfb (xvfb-run -a), captures its participant window with
// xwd, and types the operator keys into its console window with xdotool.
TEST(WindowSinkUnderXvfb, ShowsTheFrameAndReceivesOperatorKeys) {
  const std::string title = "HSC ui window test";
  const double theta = 0.7;
  const double cart = 1.5;
  // Under the sanitizer build, two third-party findings inside Qt's xcb platform are waived for
  // this child only (a binary built without the sanitizer ignores both variables):
  // libxkbcommon-x11 passes strndup an X reply that is not NUL-terminated (reported by
  // strict_string_checks through the strndup interceptor), and libdbus keeps a buffer until
  // exit (suppressed by library name). Every other check stays on.
  ChildOptions probe_options;
  probe_options.environment = {
      "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:"
      "intercept_strndup=0",
      std::string("LSAN_OPTIONS=suppressions=") + HSC_UI_PROBE_LSAN_SUPPRESSIONS};
  auto probe = ChildProcess::Start(
      {"xvfb-run", "-a", "-s", "-screen 0 1400x800x24", HSC_UI_WINDOW_PROBE, "--title", title,
       "--state", "paused", "--theta", "0.7", "--cart", "1.5", "--seconds", "40"},
      probe_options);
  const auto xauthority_line = probe->WaitForLine("xauthority ", 30s);
  ASSERT_TRUE(xauthority_line.has_value()) << probe->Output();
  const std::string xauthority = xauthority_line->substr(xauthority_line->find("xauthority ") + 11);
  const auto display_line = probe->WaitForLine("display ", 30s);
  ASSERT_TRUE(display_line.has_value()) << probe->Output();
  const std::string display = display_line->substr(display_line->find("display ") + 8);
  ASSERT_NE(display, "none") << probe->Output();
  ASSERT_TRUE(probe->WaitForLine("shown participant", 30s).has_value()) << probe->Output();

  // The frame on screen: bob and cart found by colour, as far apart as the geometry says.
  const hsc::test::TempDir dir("ui-xwd");
  const auto dump = dir / "participant.xwd";
  // The private server's cookie (xvfb-run's XAUTHORITY) and name, for the X clients below.
  ChildOptions with_display;
  with_display.environment = {"DISPLAY=" + display, "XAUTHORITY=" + xauthority};
  auto xwd = ChildProcess::Start(
      {"xwd", "-display", display, "-name", title + " participant", "-out", dump.string()},
      with_display);
  const auto xwd_status = xwd->WaitForExit(20s);
  ASSERT_TRUE(xwd_status.has_value() && xwd_status->Succeeded()) << xwd->Output();
  const XwdImage shot = ReadXwd(dump);
  EXPECT_GE(shot.width, 1280);
  EXPECT_GE(shot.height, 720);
  const test::ColourBlob bob =
      test::FindColour(shot.bgr.data(), shot.width, shot.height, palette::kBob);
  const test::ColourBlob cart_blob =
      test::FindColour(shot.bgr.data(), shot.width, shot.height, palette::kCart);
  ASSERT_GT(bob.count, 100u);
  ASSERT_GT(cart_blob.count, 100u);
  const SceneGeometry g = MakeSceneGeometry(DisplayConfig{});
  const core::State x(theta, 0.0, cart, 0.0);
  const PixelPoint bob_px = BobPixel(g, x);
  const PixelPoint cart_px = CartPixel(g, x);
  EXPECT_NEAR(bob.centroid_x - cart_blob.box_centre_x(), bob_px.x - cart_px.x, 1.5);
  EXPECT_NEAR(bob.centroid_y - cart_blob.box_centre_y(), bob_px.y - cart_px.y, 1.5);
  // The window shows the frame from its top-left corner.
  EXPECT_NEAR(bob.centroid_x, bob_px.x, 1.5);
  EXPECT_NEAR(bob.centroid_y, bob_px.y, 1.5);

  // "c" into the participant window opens the console.
  auto next =
      ChildProcess::Start({"xdotool", "search", "--onlyvisible", "--name", title + " participant",
                           "windowfocus", "--sync", "key", "--window", "%1", "c"},
                          with_display);
  const auto next_status = next->WaitForExit(20s);
  ASSERT_TRUE(next_status.has_value() && next_status->Succeeded()) << next->Output();
  ASSERT_TRUE(probe->WaitForLine("shown console", 20s).has_value()) << probe->Output();

  // The operator keys, typed into the console window found by its name.
  auto xdotool = ChildProcess::Start(
      {"xdotool", "search", "--onlyvisible", "--name", title + " console", "windowfocus", "--sync",
       "key", "--window", "%1", "space", "a", "e", "Escape", "r", "n", "p", "q"},
      with_display);
  const auto xdotool_status = xdotool->WaitForExit(20s);
  ASSERT_TRUE(xdotool_status.has_value() && xdotool_status->Succeeded()) << xdotool->Output();
  ASSERT_TRUE(probe->WaitForLine("bye", 20s).has_value()) << probe->Output();
  const auto status = probe->WaitForExit(20s);
  ASSERT_TRUE(status.has_value()) << probe->Output();
  EXPECT_TRUE(status->Succeeded()) << status->Describe() << "\n" << probe->Output();
  for (const char* line : {"key 32 action start_or_continue", "key 97 action abort_trial",
                           "key 101 action emergency_stop", "key 27 action emergency_stop",
                           "key 114 action reset_device", "key 110 action add_note",
                           "key 112 action none", "key 113 action quit"}) {
    EXPECT_EQ(probe->CountLines(line), 1) << line << "\n" << probe->Output();
  }
}

}  // namespace
}  // namespace hsc::ui
