#pragma once

// The participant's screen (ARCHITECTURE §7): the cart-pendulum scene with its clock, and the
// countdown, rest, set-break, instructions and completion screens. It draws from a plain
// description holding only the displayed task state, so nothing on screen can show whether an
// input was accepted or rejected: for the same description the frame is the same.

#include <array>
#include <optional>

#include "hsc/core/model/task_state.hpp"
#include "hsc/ui/image.hpp"
#include "hsc/ui/scene_geometry.hpp"

namespace hsc::ui {

enum class ScreenKind {
  kInstructions,     ///< What to do, before the first trial.
  kCountdown,        ///< 3-2-1 over the scene at its start state.
  kTrial,            ///< The live scene and the trial clock.
  kRest,             ///< "Relax, the robot is moving back".
  kSetBreak,         ///< Between sets.
  kSessionComplete,  ///< The end.
};

/// Everything one participant frame shows.
struct ParticipantScreen {
  ScreenKind kind = ScreenKind::kTrial;
  core::TaskState task;             ///< Drawn on kTrial and kCountdown.
  int countdown = 3;                ///< The digit on kCountdown (1..9).
  int sets_done = 0;                ///< kSetBreak: "Set <sets_done> of <set_count> done".
  int set_count = 0;                ///< 0 hides the "of N".
  double break_remaining_s = -1.0;  ///< kSetBreak: time left; negative hides it.
  /// The mouse arm (device/human_input.hpp): the participant's hand, the pointer, along the
  /// track in cart metres. kTrial and kCountdown then draw the virtual spring from the cart to
  /// it, so a refused push shows as the spring stretching while the cart stays. Empty: no spring
  /// (the robot, a gamepad, the pointer outside the window).
  std::optional<double> hand_cart_m;
};

/// Draws participant frames of one fixed size. Construction pre-renders the static track; Draw
/// then copies it and draws the moving parts and text.
class ParticipantDisplay {
 public:
  /// @throws std::invalid_argument naming the field if the config is unusable.
  explicit ParticipantDisplay(const DisplayConfig& config);

  const DisplayConfig& config() const { return config_; }
  const SceneGeometry& geometry() const { return geometry_; }

  /// An image of the configured size to draw into (allocate once, reuse every frame).
  Image MakeFrame() const;

  /// Draws `screen` into `frame`, which must be config().width_px × height_px (aborts
  /// otherwise: a programmer error). Does not throw. The trial screen's clock is composed from
  /// glyphs and the goal ring from a patch, both rendered at construction, so a trial frame
  /// makes only the few heap allocations inside OpenCV's antialiased circles; text screens
  /// allocate inside cv::putText.
  void Draw(const ParticipantScreen& screen, Image* frame) const;

 private:
  /// A character of the clock pre-rendered on the background colour, with margins.
  struct Glyph {
    Image patch;
    int advance_px = 0;
  };

  void DrawScene(const core::TaskState& task, bool show_clock, Image* frame) const;
  void DrawSpring(const core::TaskState& task, double hand_cart_m, Image* frame) const;
  void DrawClockText(int seconds_left, Image* frame) const;

  DisplayConfig config_;
  SceneGeometry geometry_;
  Image background_;
  std::array<Glyph, 12> clock_glyphs_;  ///< '0'..'9', ' ', 's'
  Image goal_patch_;                    ///< The goal ring, centred, on the background colour.
  int clock_glyph_pad_px_ = 0;
  int clock_glyph_ascent_px_ = 0;
};

}  // namespace hsc::ui
