// A small program for the window backend's tests: opens the participant window with a known
// frame, waits for "c" typed into it, then opens the operator console window and reports every
// key that window receives and what MapKey makes of it, until the quit key or a deadline.
//
//   hsc_ui_window_probe --title T [--state paused] [--theta 0.7] [--cart 1.5] [--seconds 20]
//
// Prints "xauthority <XAUTHORITY>", "display <DISPLAY>", "shown participant", "shown console", "key
// <code> action <name>" lines, "bye" on quit; exits 0 on quit, 2 with "error: <what>" when a window
// cannot be opened, 3 on the deadline.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "hsc/ui/operator_console.hpp"
#include "hsc/ui/operator_keys.hpp"
#include "hsc/ui/participant_display.hpp"
#include "hsc/ui/window_sink.hpp"

namespace {

hsc::ui::RunnerState ParseState(const std::string& name) {
  using hsc::ui::RunnerState;
  for (RunnerState s : {RunnerState::kReady, RunnerState::kCountdown, RunnerState::kTrial,
                        RunnerState::kRest, RunnerState::kSetBreak, RunnerState::kPaused,
                        RunnerState::kFaulted, RunnerState::kDone, RunnerState::kQuit}) {
    if (name == hsc::ui::RunnerStateName(s)) return s;
  }
  throw std::invalid_argument("--state '" + name + "': expected a runner state such as paused");
}

int Run(int argc, char** argv) {
  std::string title = "HSC probe";
  std::string state_name = "paused";
  double theta = 0.7;
  double cart = 1.5;
  double seconds = 20.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const std::string value = argv[i + 1];
    if (flag == "--title") {
      title = value;
    } else if (flag == "--state") {
      state_name = value;
    } else if (flag == "--theta") {
      theta = std::stod(value);
    } else if (flag == "--cart") {
      cart = std::stod(value);
    } else if (flag == "--seconds") {
      seconds = std::stod(value);
    } else {
      throw std::invalid_argument("unknown option '" + flag + "'");
    }
  }
  const hsc::ui::RunnerState state = ParseState(state_name);
  const char* display = std::getenv("DISPLAY");
  const char* xauthority = std::getenv("XAUTHORITY");
  std::printf("xauthority %s\n",
              xauthority != nullptr && *xauthority != '\0' ? xauthority : "none");
  std::printf("display %s\n", display != nullptr && *display != '\0' ? display : "none");
  std::fflush(stdout);

  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1e3));

  // The participant window first, alone on screen until the test has captured it and typed
  // "c" into it; then the console window opens over it.
  hsc::ui::WindowSink participant_window(title + " participant");
  const hsc::ui::ParticipantDisplay display_drawer(hsc::ui::DisplayConfig{});
  hsc::ui::Image frame = display_drawer.MakeFrame();
  hsc::ui::ParticipantScreen screen;
  screen.task.trial_time_s = 3.0;
  screen.task.x = hsc::core::State(theta, 0.0, cart, 0.0);
  display_drawer.Draw(screen, &frame);
  participant_window.Show(frame);
  for (int i = 0; i < 10; ++i) participant_window.PollKey(20);  // let it map and paint
  std::printf("shown participant\n");
  std::fflush(stdout);
  bool go_on = false;
  while (!go_on && std::chrono::steady_clock::now() < deadline) {
    go_on = (participant_window.PollKey(20) & 0xFF) == 'c';
  }
  if (!go_on) {
    std::printf("timeout\n");
    return 3;
  }

  hsc::ui::WindowSink console_window(title + " console");
  const hsc::ui::OperatorConsole console;
  hsc::ui::Image console_frame = console.MakeFrame();
  hsc::ui::ConsoleStatus status;
  status.participant_code = "P-TEST";
  status.runner_state = state;
  console.Draw(status, frame, &console_frame);
  console_window.Show(console_frame);
  for (int i = 0; i < 10; ++i) console_window.PollKey(20);
  std::printf("shown console\n");
  std::fflush(stdout);

  while (std::chrono::steady_clock::now() < deadline) {
    const int key = console_window.PollKey(20);
    if (key < 0) continue;
    const hsc::ui::OperatorIntent intent = hsc::ui::MapKey(key, state);
    std::printf("key %d action %s\n", key & 0xFFFF, hsc::ui::ToString(intent));
    std::fflush(stdout);
    if (intent == hsc::ui::OperatorIntent::kQuit) {
      std::printf("bye\n");
      std::fflush(stdout);
      // Keep the window a moment so the sender's key release still finds it.
      for (int i = 0; i < 25; ++i) console_window.PollKey(20);
      return 0;
    }
  }
  std::printf("timeout\n");
  return 3;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::printf("error: %s\n", e.what());
    std::fflush(stdout);
    return 2;
  }
}
