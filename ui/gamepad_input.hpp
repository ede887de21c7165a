#pragma once

// A gamepad's analog stick as the participant's input (device/human_input.hpp, "gamepad"),
// through SDL2's game-controller API: SDL's own database maps common pads (Xbox, PlayStation,
// Switch and many more) to one layout, so the lateral axis is the left stick's x on every pad it
// knows; SDL_GAMECONTROLLERCONFIG (or SDL_GAMECONTROLLERCONFIG_FILE) adds a pad it does not.
// Only SDL's game-controller subsystem is started (SDL_INIT_GAMECONTROLLER): no window, and
// events are delivered without window focus. SDL's events (axis motion, a pad plugged or
// pulled) are handled on the thread that calls Poll, the display loop's. A pad plugged in after
// the participant's was pulled out is opened in its place: the reading is connected again and
// lost() is cleared (what to do about the trial the loss aborted is the operator's call).

#include <cstdint>
#include <optional>
#include <string>

namespace hsc::ui {

struct GamepadReading {
  bool connected = false;    ///< False once the pad is pulled (or was never there).
  double axis = 0.0;         ///< Left stick x, −1 (left) … 1 (right); 0 while not connected.
  std::uint64_t events = 0;  ///< SDL events handled so far (axis motion, hot-plug).
};

class GamepadInput {
 public:
  /// Starts SDL's game-controller subsystem and opens the first pad SDL recognises as a game
  /// controller. @throws std::runtime_error "no gamepad: …" naming what SDL found (no joystick
  /// at all, or joysticks none of which SDL's database maps, with their names) and what to do.
  GamepadInput();
  /// Closes the pad and stops the subsystem.
  ~GamepadInput();
  GamepadInput(const GamepadInput&) = delete;
  GamepadInput& operator=(const GamepadInput&) = delete;

  /// Handles SDL's pending events and returns the newest reading. Never blocks.
  GamepadReading Poll();
  /// The pad's name as SDL's database gives it (e.g. "Xbox One Controller").
  const std::string& name() const { return name_; }
  /// Why the pad is gone ("gamepad '<name>' was disconnected"), while it is (empty again once
  /// a pad is plugged back in).
  const std::optional<std::string>& lost() const { return lost_; }

 private:
  /// Opens the pad at SDL's `device_index` as the participant's; false if SDL cannot.
  bool Open(int device_index);

  void* controller_ = nullptr;  // SDL_GameController*
  std::int32_t instance_id_ = -1;
  std::string name_;
  GamepadReading reading_;
  std::optional<std::string> lost_;
};

}  // namespace hsc::ui
