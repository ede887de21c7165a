#pragma once

// The participant's input device on the station (`--arm mouse|gamepad`, device/human_input.hpp):
// read on the display loop's thread once per loop, sent to the device through the link (the
// in-process slot, or hsc_HandleInput over DDS), and shown: the mouse's hand and spring on the
// participant display, the device's name on the operator console.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "hsc/device/human_input.hpp"
#include "hsc/ui/gamepad_input.hpp"
#include "hsc/ui/scene_geometry.hpp"
#include "hsc/ui/window_sink.hpp"

namespace hsc::app {

/// "robot" (the NACT-3D or the simulated arm's --participant-model), "mouse", "gamepad", or
/// either with its parameters ("mouse:spring=K,damping=C", "gamepad:force=F,deadzone=Z").
/// Returns the human input parameters, or nothing for "robot".
/// @throws CommandError naming the value and what was expected.
std::optional<device::HumanInputParams> ParseArm(const std::string& text);

/// One reading, as the device and the display take it.
struct ParticipantInputReading {
  device::HandleInput input;
  /// The mouse's hand along the track (cart metres) while the pointer is over the frame.
  std::optional<double> hand_cart_m;
};

class ParticipantInput {
 public:
  /// A gamepad is opened here (SDL), so a missing one is refused before anything is stored.
  /// @throws CommandError "--arm gamepad: no gamepad: …".
  ParticipantInput(const device::HumanInputParams& params, double k_cart);
  ~ParticipantInput();

  /// Reads the device now. Mouse: the pointer over `participant_window`'s frame, mapped through
  /// `geometry` to the track and by 1/k_cart to the arm frame; nothing is present while it is
  /// outside the frame (the spring lets go). Gamepad: SDL's events, then the left stick.
  ParticipantInputReading Read(ui::WindowSink* participant_window,
                               const ui::SceneGeometry& geometry);
  /// The same with the mouse pointer given, in frame pixels (nothing: outside the frame), as
  /// a window of the program's own reports it (the operator station's participant window).
  ParticipantInputReading Read(const std::optional<ui::PixelPoint>& pointer,
                               const ui::SceneGeometry& geometry);

  /// What the console shows, short: "mouse (200 N/m)" or "gamepad (12 N)", with " - pointer
  /// out" (outside the participant window) or " - UNPLUGGED".
  std::string Describe() const;
  /// The device and all its parameters, for the terminal: the pad's name, the spring.
  std::string DescribeInFull() const;
  /// Why the device is gone (a pad pulled out), once it is.
  std::optional<std::string> lost() const;
  const device::HumanInputParams& params() const { return params_; }

 private:
  device::HumanInputParams params_;
  double k_cart_;
  std::unique_ptr<ui::GamepadInput> gamepad_;
  std::uint64_t seq_ = 0;
  bool present_ = true;  // a pad opened is there; a pointer until read otherwise
  bool read_ = false;
};

}  // namespace hsc::app
