#pragma once

// The session's screens: the participant display and the operator console, drawn on the main
// thread from the runner's newest snapshot (so the filter loop never waits on drawing), in a
// real window (keys work) or offscreen (one PNG of each screen as it first appears).

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "hsc/app/cli/participant_input.hpp"
#include "hsc/app/session/session_runner.hpp"
#include "hsc/ui/image.hpp"
#include "hsc/ui/operator_console.hpp"
#include "hsc/ui/participant_display.hpp"

namespace hsc::app {

/// kView: the screens go to a SessionView (the operator station's window); never parsed from a
/// command line.
enum class DisplayMode { kWindow, kOffscreen, kNone, kView };

/// A display the session does not own (`hsc station`'s window): the display loop hands it each
/// frame it draws and takes from it what the operator asked, on the display loop's thread, so
/// the station's buttons reach the runner exactly as the console's keys do.
class SessionView {
 public:
  virtual ~SessionView() = default;
  /// Each frame: what the console shows, the participant's screen and the console's screen.
  virtual void Show(const ui::ConsoleStatus& status, const ui::Image& participant,
                    const ui::Image& console) = 0;
  /// The intents asked for since the last call, in order (as the keys' `ui::MapKey` gives them).
  virtual std::vector<OperatorIntent> TakeIntents() = 0;
  /// The notes typed since the last call; each is written with the moment it was taken at.
  virtual std::vector<std::string> TakeNotes() = 0;
  /// The set-up as the device acknowledged it, once the walk-through is done (and again when a
  /// restarted device got it re-applied); on the runner's thread.
  virtual void SetupAcknowledged(const SetupReport& /*report*/) {}
  /// `--arm mouse`: where the pointer is over the participant's frame (frame pixels), or
  /// nothing while it is outside; on the display loop's thread.
  virtual std::optional<ui::PixelPoint> Pointer() { return std::nullopt; }
};

/// "window", "offscreen" or "none". @throws CommandError otherwise.
DisplayMode ParseDisplayMode(const std::string& text);

ui::ParticipantScreen ParticipantScreenFor(const RunnerSnapshot& snapshot);
ui::ConsoleStatus ConsoleStatusFor(const RunnerSnapshot& snapshot, const std::string& code,
                                   int session_number, double trial_duration_s);
/// The state the console shows and the keys act on: a session the operator quit shows as done.
ui::RunnerState UiState(RunnerState state);

/// The progress lines of a session on a text output (`hsc session run`'s stdout): a line when a
/// trial starts and one for each message the runner sets (a fault, a refusal, a storage
/// problem), from the snapshots the display reads anyway.
class ProgressPrinter {
 public:
  /// `out` null: prints nothing.
  explicit ProgressPrinter(std::ostream* out) : out_(out) {}
  void Update(const RunnerSnapshot& snapshot);

 private:
  std::ostream* out_;
  bool was_in_trial_ = false;
  int plan_index_ = -1;
  int attempt_ = 0;
  std::uint32_t message_count_ = 0;
};

struct DisplayLoopOptions {
  DisplayMode mode = DisplayMode::kNone;
  std::filesystem::path frames_dir;  ///< Offscreen: where the PNGs go.
  ui::DisplayConfig display;
  std::string participant_code;
  int session_number = 1;
  /// A line per trial started ("set S trial T attempt A: running") and per fault, for the
  /// terminal (and for scripts that follow a session); nullptr: none.
  std::ostream* progress = nullptr;
  /// Called for the console's "add note" key with a description of the moment.
  std::function<void(const std::string&)> on_note;
  /// Window mode: the participant window's top-left corner on the desktop (the participant's
  /// monitor, e.g. x = the operator monitor's width); empty: where the window system puts it.
  std::optional<ui::PixelPoint> participant_window_at;
  /// When set, the runner's plan position (trials of the plan behind it) is stored here as
  /// the session goes (e.g. for a study-wide progress bar).
  std::atomic<int>* plan_index = nullptr;
  /// The participant's mouse or gamepad (`--arm`), read once per loop and sent through
  /// `input_link` to the device; a pad pulled out is reported to the runner as a fault. Null:
  /// the robot (nothing read here).
  ParticipantInput* input = nullptr;
  device::DeviceLink* input_link = nullptr;
  /// Called on the display loop's thread after each frame is drawn and shown (window mode: once
  /// the participant's frame is painted, before the console's is drawn) or saved (offscreen),
  /// with what it showed: the runner's snapshot and the console's status
  /// (e.g. for a console shown elsewhere, a log, or a latency measurement).
  std::function<void(const RunnerSnapshot&, const ui::ConsoleStatus&)> on_frame;
  /// kView: where the frames go and the operator's intents and notes come from.
  SessionView* view = nullptr;
};

/// `--participant-window X,Y` (desktop pixels, both ≥ 0) → the participant window's top-left
/// corner; "" → none (where the window system puts it). @throws CommandError naming the text and
/// what was expected.
std::optional<ui::PixelPoint> ParseWindowPosition(const std::string& text);

struct DisplayLoopResult {
  long frames_drawn = 0;
  int pngs_written = 0;
};

/// Draws until `runner_done` becomes true. In window mode, operator keys are posted to the
/// runner. @throws std::runtime_error (window mode without a usable DISPLAY) before drawing.
DisplayLoopResult RunDisplayLoop(SessionRunner& runner, const DisplayLoopOptions& options,
                                 const std::atomic<bool>& runner_done,
                                 const std::atomic<bool>& interrupted);

}  // namespace hsc::app
