#include "hsc/app/cli/session_display.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "hsc/app/cli/station.hpp"
#include "hsc/device/fault_text.hpp"
#include "hsc/ui/offscreen_sinks.hpp"
#include "hsc/ui/operator_keys.hpp"
#include "hsc/ui/window_sink.hpp"

namespace hsc::app {

DisplayMode ParseDisplayMode(const std::string& text) {
  if (text == "window") return DisplayMode::kWindow;
  if (text == "offscreen") return DisplayMode::kOffscreen;
  if (text == "none") return DisplayMode::kNone;
  throw CommandError("--display '" + text + "': expected window, offscreen or none");
}

ui::RunnerState UiState(RunnerState state) {
  return state == RunnerState::kQuit ? RunnerState::kDone : state;
}

ui::ParticipantScreen ParticipantScreenFor(const RunnerSnapshot& s) {
  ui::ParticipantScreen screen;
  screen.task.trial_time_s = s.trial_time_s;
  screen.task.x = core::State(s.x[0], s.x[1], s.x[2], s.x[3]);
  switch (s.state) {
    case RunnerState::kReady:
      screen.kind = ui::ScreenKind::kInstructions;
      break;
    case RunnerState::kCountdown:
      screen.kind = ui::ScreenKind::kCountdown;
      screen.countdown = std::max(1, static_cast<int>(std::ceil(s.remaining_s)));
      break;
    case RunnerState::kTrial:
      screen.kind = ui::ScreenKind::kTrial;
      break;
    case RunnerState::kSetBreak:
      screen.kind = ui::ScreenKind::kSetBreak;
      screen.sets_done = s.set_index;
      screen.set_count = s.set_count;
      screen.break_remaining_s = s.remaining_s;
      break;
    case RunnerState::kDone:
    case RunnerState::kQuit:
      screen.kind = ui::ScreenKind::kSessionComplete;
      break;
    default:
      screen.kind = ui::ScreenKind::kRest;
      break;
  }
  return screen;
}

ui::ConsoleStatus ConsoleStatusFor(const RunnerSnapshot& s, const std::string& code,
                                   int session_number, double trial_duration_s) {
  ui::ConsoleStatus status;
  status.participant_code = code;
  status.session_number = session_number;
  status.set_number = s.set_index + 1;
  status.set_count = s.set_count;
  status.trial_number = s.trial_in_set + 1;
  status.trial_count = s.trials_in_set;
  status.trial_time_s = s.trial_time_s;
  status.trial_duration_s = trial_duration_s;
  if (s.criterion_active && s.live_actions > 0) {
    status.live_pra_percent = 100.0 * s.live_rejected / s.live_actions;
  }
  status.success = s.success;
  status.balanced_now = s.in_region;
  status.balance_time_s = s.balance_time_s;
  switch (s.device_mode) {
    case device::DeviceMode::kDisabled:
      status.device_mode = "disabled";
      break;
    case device::DeviceMode::kEnabled:
      status.device_mode = s.state == RunnerState::kRest || s.state == RunnerState::kSetBreak
                               ? "re-homing"
                               : "admittance";
      break;
    case device::DeviceMode::kSafeHold:
      status.device_mode = "SAFE HOLD";
      break;
  }
  if (s.lockstep) status.device_mode += " (lockstep)";
  // Momentary faults of the newest device tick, in words (latched ones come as the message).
  constexpr std::uint32_t kMomentary = device::kFaultWorkspace | device::kFaultVelocity |
                                       device::kFaultForceClamp | device::kFaultSensor |
                                       device::kFaultOverrun;
  if ((s.device_faults & kMomentary) != 0) {
    status.device_mode += " - " + device::DescribeFaults(s.device_faults & kMomentary);
  }
  status.fault_text = std::string(s.message.data(), strnlen(s.message.data(), s.message.size()));
  status.loop_jitter_p99_ms = 1e3 * s.device_period_error_p99_s;
  status.runner_state = UiState(s.state);
  if (s.setup_step < kSetupStepCount) {
    const std::string prompt(s.setup_prompt.data(),
                             strnlen(s.setup_prompt.data(), s.setup_prompt.size()));
    for (int i = 0; i < kSetupStepCount; ++i) {
      const char* mark = i < s.setup_step ? "[x] " : (i == s.setup_step ? "[>] " : "[ ] ");
      status.setup_checklist.push_back(mark +
                                       std::string(SetupStepName(static_cast<SetupStep>(i))));
    }
    status.setup_prompt = "Set-up " + std::to_string(s.setup_step + 1) + "/" +
                          std::to_string(kSetupStepCount) + ", " +
                          SetupStepName(static_cast<SetupStep>(s.setup_step)) + ": " + prompt +
                          (s.setup_waiting ? ".  Space / S: done,  Q: stop" : "  (scripted)");
  }
  return status;
}

namespace {

const char* KindName(ui::ScreenKind kind) {
  switch (kind) {
    case ui::ScreenKind::kInstructions:
      return "instructions";
    case ui::ScreenKind::kCountdown:
      return "countdown";
    case ui::ScreenKind::kTrial:
      return "trial";
    case ui::ScreenKind::kRest:
      return "rest";
    case ui::ScreenKind::kSetBreak:
      return "set-break";
    case ui::ScreenKind::kSessionComplete:
      return "session-complete";
  }
  return "screen";
}

// Where the session is, for a note: "set S, trial T, attempt A, trial time t s".
std::string Moment(const RunnerSnapshot& s) {
  return "set " + std::to_string(s.set_index + 1) + ", trial " +
         std::to_string(s.trial_in_set + 1) + ", attempt " + std::to_string(s.attempt) +
         ", trial time " + std::to_string(s.trial_time_s) + " s";
}

// The key's intent as the runner takes it: the start key confirms what waits for a confirmation
// (a set-up step, a restarted device), the reset key re-enables a restarted device too, and a
// note is written here.
void PostIntent(SessionRunner& runner, OperatorIntent intent, const RunnerSnapshot& s,
                const DisplayLoopOptions& options) {
  switch (intent) {
    case OperatorIntent::kStartOrContinue:
      if (s.setup_waiting) {
        runner.Post(OperatorIntent::kConfirmSetupStep);
        break;
      }
      runner.Post(s.state == RunnerState::kFaulted ? OperatorIntent::kConfirmEnable
                                                   : OperatorIntent::kStartOrContinue);
      break;
    case OperatorIntent::kResetDevice:
      runner.Post(OperatorIntent::kResetDevice);
      runner.Post(OperatorIntent::kConfirmEnable);
      break;
    case OperatorIntent::kAddNote:
      if (options.on_note) options.on_note("operator marker at " + Moment(s));
      break;
    case OperatorIntent::kNone:
      break;
    case OperatorIntent::kPause:
    case OperatorIntent::kAbortTrial:
    case OperatorIntent::kEmergencyStop:
    case OperatorIntent::kConfirmEnable:
    case OperatorIntent::kQuit:
    case OperatorIntent::kConfirmSetupStep:
      runner.Post(intent);
      break;
  }
}

}  // namespace

std::optional<ui::PixelPoint> ParseWindowPosition(const std::string& text) {
  if (text.empty()) return std::nullopt;
  ui::PixelPoint at;
  char comma = 0;
  std::istringstream in(text);
  if (!(in >> at.x >> comma >> at.y) || comma != ',' || !(in >> std::ws).eof() || at.x < 0 ||
      at.y < 0) {
    throw CommandError("--participant-window '" + text +
                       "': expected X,Y in desktop pixels, both >= 0 (e.g. 1920,0 for a "
                       "participant monitor right of a 1920-pixel-wide operator monitor)");
  }
  return at;
}

void ProgressPrinter::Update(const RunnerSnapshot& s) {
  if (out_ == nullptr) return;
  const bool in_trial = s.state == RunnerState::kTrial;
  if (in_trial && (!was_in_trial_ || s.plan_index != plan_index_ || s.attempt != attempt_)) {
    *out_ << "set " << s.set_index + 1 << " trial " << s.trial_in_set + 1 << " attempt "
          << s.attempt << ": running" << std::endl;
  }
  was_in_trial_ = in_trial;
  plan_index_ = s.plan_index;
  attempt_ = s.attempt;
  // By count, not text: the same fault twice is printed twice.
  if (s.message_count != message_count_ && s.message[0] != '\0') {
    *out_ << "runner: "
          << std::string(s.message.data(), strnlen(s.message.data(), s.message.size()))
          << std::endl;
  }
  message_count_ = s.message_count;
}

DisplayLoopResult RunDisplayLoop(SessionRunner& runner, const DisplayLoopOptions& options,
                                 const std::atomic<bool>& runner_done,
                                 const std::atomic<bool>& interrupted) {
  DisplayLoopResult result;
  ProgressPrinter progress(options.progress);
  if (options.mode == DisplayMode::kNone) {
    bool quit_posted = false;
    while (!runner_done.load()) {
      if (interrupted.load() && !quit_posted) quit_posted = runner.Post(OperatorIntent::kQuit);
      RunnerSnapshot snapshot;
      if (runner.ReadSnapshot(&snapshot)) {
        progress.Update(snapshot);
        if (options.plan_index != nullptr) options.plan_index->store(snapshot.plan_index);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return result;
  }
  std::unique_ptr<ui::WindowSink> participant_window;
  std::unique_ptr<ui::WindowSink> console_window;
  if (options.mode == DisplayMode::kWindow) {
    if (const auto problem = ui::XDisplayProblem()) {
      throw CommandError("--display window: " + *problem +
                         " (use --display offscreen on a machine without a screen)");
    }
    participant_window = std::make_unique<ui::WindowSink>("HSC Trainer - participant",
                                                          options.participant_window_at);
    console_window = std::make_unique<ui::WindowSink>("HSC Trainer - operator console");
  } else if (options.mode == DisplayMode::kView) {
    if (options.view == nullptr) throw std::invalid_argument("a view display needs its view");
  } else {
    std::filesystem::create_directories(options.frames_dir);
  }
  const ui::ParticipantDisplay display(options.display);
  const ui::OperatorConsole console;
  ui::Image frame = display.MakeFrame();
  ui::Image console_frame = console.MakeFrame();
  std::set<ui::ScreenKind> saved;
  bool quit_posted = false;
  bool input_loss_reported = false;
  // Window mode draws each new state of the runner once, as soon as it is published (once a
  // filter period), and between them reads the person's input about every millisecond
  // (PollKey(1) waits for keys meanwhile): a pointer change reaches the device within a
  // millisecond or two instead of up to a frame later, and the loop no longer redraws the same
  // state as fast as it can (device/README.md, "Human input"). A state seen unchanged is
  // still redrawn every kRedrawEvery, so the windows never look frozen.
  constexpr auto kRedrawEvery = std::chrono::milliseconds(100);
  double drawn_session_time_s = -1.0;
  std::uint32_t drawn_message_count = 0;
  auto drawn_at = std::chrono::steady_clock::now() - kRedrawEvery;
  while (true) {
    std::optional<double> hand_cart_m;
    if (options.input != nullptr) {
      const ParticipantInputReading reading =
          options.mode == DisplayMode::kView
              ? options.input->Read(options.view->Pointer(), display.geometry())
              : options.input->Read(participant_window.get(), display.geometry());
      if (options.input_link != nullptr) options.input_link->SendHandleInput(reading.input);
      hand_cart_m = reading.hand_cart_m;
      // Once per loss: a pad plugged back in clears it, and a second loss is reported again.
      const std::optional<std::string>& lost = options.input->lost();
      if (lost && !input_loss_reported) runner.ReportInputLost(*lost);
      input_loss_reported = lost.has_value();
    }
    const bool last = runner_done.load();
    if (interrupted.load() && !quit_posted) {
      runner.Post(OperatorIntent::kQuit);
      quit_posted = true;
    }
    RunnerSnapshot snapshot;
    if (runner.ReadSnapshot(&snapshot)) {
      progress.Update(snapshot);
      if (options.mode == DisplayMode::kWindow && !last) {
        const auto now = std::chrono::steady_clock::now();
        if (snapshot.session_time_s == drawn_session_time_s &&
            snapshot.message_count == drawn_message_count && now - drawn_at < kRedrawEvery) {
          const int key = console_window->PollKey(1);
          if (key >= 0)
            PostIntent(runner, ui::MapKey(key, UiState(snapshot.state)), snapshot, options);
          continue;
        }
        drawn_session_time_s = snapshot.session_time_s;
        drawn_message_count = snapshot.message_count;
        drawn_at = now;
      }
      ui::ParticipantScreen screen = ParticipantScreenFor(snapshot);
      screen.hand_cart_m = hand_cart_m;
      display.Draw(screen, &frame);
      ui::ConsoleStatus status =
          ConsoleStatusFor(snapshot, options.participant_code, options.session_number,
                           options.display.trial_duration_s);
      if (options.input != nullptr) status.input_device = options.input->Describe();
      ++result.frames_drawn;
      if (options.mode == DisplayMode::kWindow) {
        // The participant's frame first: it is painted by this PollKey, before the console's
        // frame is drawn, so drawing the console adds nothing to what the person waits for
        // (device/README.md, "Human input"). The console's frame is painted by the next poll,
        // a millisecond later.
        participant_window->Show(frame);
        const int key = console_window->PollKey(1);
        if (key >= 0)
          PostIntent(runner, ui::MapKey(key, UiState(snapshot.state)), snapshot, options);
        if (options.on_frame) options.on_frame(snapshot, status);
        console.Draw(status, frame, &console_frame);
        console_window->Show(console_frame);
        if (last) break;
        continue;
      }
      console.Draw(status, frame, &console_frame);
      if (options.mode == DisplayMode::kView) {
        options.view->Show(status, frame, console_frame);
        for (const OperatorIntent intent : options.view->TakeIntents()) {
          PostIntent(runner, intent, snapshot, options);
        }
        for (const std::string& note : options.view->TakeNotes()) {
          if (options.on_note) options.on_note(note + " (at " + Moment(snapshot) + ")");
        }
      } else if (saved.insert(screen.kind).second ||
                 (last && screen.kind == ui::ScreenKind::kSessionComplete &&
                  saved.count(screen.kind) == 0)) {
        const std::string name = KindName(screen.kind);
        ui::WritePng(frame, options.frames_dir / ("participant-" + name + ".png"));
        ui::WritePng(console_frame, options.frames_dir / ("console-" + name + ".png"));
        result.pngs_written += 2;
      }
      if (options.on_frame) options.on_frame(snapshot, status);
    }
    if (last) break;
    if (options.mode != DisplayMode::kWindow) {
      std::this_thread::sleep_for(std::chrono::milliseconds(16));
    }
  }
  return result;
}

}  // namespace hsc::app
