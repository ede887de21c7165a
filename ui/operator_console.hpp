#pragma once

// The operator's console: the participant view mirrored small, the session's position and live
// indicators, device state, and the key legend with the keys usable now highlighted.

#include <limits>
#include <string>
#include <vector>

#include "hsc/ui/image.hpp"
#include "hsc/ui/operator_keys.hpp"

namespace hsc::ui {

/// What the console shows; the app fills it from the runner, the filter and the device.
struct ConsoleStatus {
  std::string participant_code;
  int session_number = 0;  ///< 1-based; 0 hides.
  int set_number = 0;      ///< 1-based; 0 hides.
  int set_count = 0;
  int trial_number = 0;  ///< 1-based within the set; 0 hides.
  int trial_count = 0;
  double trial_time_s = 0.0;
  double trial_duration_s = 30.0;
  double live_pra_percent = std::numeric_limits<double>::quiet_NaN();  ///< NaN: "–".
  bool success = false;       ///< Reached the goal at least once this trial.
  bool balanced_now = false;  ///< Inside the balance region now.
  double balance_time_s = 0.0;
  std::string device_mode;  ///< e.g. "admittance", "homing", "simulated".
  /// The participant's input device when it is not the robot's handle (a mouse or a gamepad,
  /// with its parameters and state); empty: the robot, and no line is drawn.
  std::string input_device;
  std::string fault_text;  ///< Empty: no fault.
  double loop_jitter_p99_ms = std::numeric_limits<double>::quiet_NaN();
  RunnerState runner_state = RunnerState::kReady;
  std::string last_note;
  /// Before the first trial: the set-up walk-through, one line per step ("[x] done",
  /// "[>] awaiting the operator", "[ ] to come"); empty once set up. While shown it replaces
  /// the four trial lines (at most four are drawn).
  std::vector<std::string> setup_checklist;
  /// The awaited set-up step and what confirming it means, drawn under the keys; empty: none.
  std::string setup_prompt;
};

struct ConsoleLayout {
  int width_px = 1280;
  int height_px = 720;
};

class OperatorConsole {
 public:
  /// @throws std::invalid_argument if the layout is smaller than 960×540.
  explicit OperatorConsole(const ConsoleLayout& layout = {});

  Image MakeFrame() const;
  /// Where the participant view is mirrored (half the console's width, 16:9).
  PixelRect mirror_rect() const { return mirror_; }
  /// Where the key legend is drawn.
  PixelRect legend_rect() const { return legend_; }

  /// Draws the console into `out` (the layout's size; aborts otherwise), with
  /// `participant_frame` (any size) scaled into mirror_rect(). Does not throw.
  void Draw(const ConsoleStatus& status, const Image& participant_frame, Image* out) const;

 private:
  ConsoleLayout layout_;
  PixelRect mirror_;
  PixelRect legend_;
};

}  // namespace hsc::ui
