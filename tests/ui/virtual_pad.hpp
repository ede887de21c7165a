#pragma once

// A gamepad for tests: SDL's virtual joystick, attached as a game controller with every axis
// and button, so that ui::GamepadInput finds and reads it through SDL's own event handling as
// it reads a pad on USB. Link SDL2 (and hsc_test_support, for the include root).

#include <SDL.h>

#include <stdexcept>

namespace hsc::ui::test {

class VirtualPad {
 public:
  VirtualPad() {
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) != 0) throw std::runtime_error(SDL_GetError());
    index_ = SDL_JoystickAttachVirtual(SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX,
                                       SDL_CONTROLLER_BUTTON_MAX, 0);
    if (index_ < 0) throw std::runtime_error(SDL_GetError());
    joystick_ = SDL_JoystickOpen(index_);
    if (joystick_ == nullptr) throw std::runtime_error(SDL_GetError());
  }
  ~VirtualPad() {
    Unplug();
    SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  }
  VirtualPad(const VirtualPad&) = delete;
  VirtualPad& operator=(const VirtualPad&) = delete;

  /// The left stick's x: −32768 (full left) … 32767 (full right).
  void SetLeftX(Sint16 value) { SDL_JoystickSetVirtualAxis(joystick_, 0, value); }
  /// Pulls the pad out (SDL reports it removed).
  void Unplug() {
    if (joystick_ != nullptr) SDL_JoystickClose(joystick_);
    joystick_ = nullptr;
    if (index_ >= 0) SDL_JoystickDetachVirtual(index_);
    index_ = -1;
  }

 private:
  int index_ = -1;
  SDL_Joystick* joystick_ = nullptr;
};

}  // namespace hsc::ui::test
