#include "hsc/ui/gamepad_input.hpp"

#include <SDL.h>

#include <algorithm>
#include <stdexcept>

namespace hsc::ui {

namespace {

// SDL's axes are int16: −32768 … 32767; both ends map to full deflection.
double AxisFraction(int value) {
  return std::clamp(static_cast<double>(value) / 32767.0, -1.0, 1.0);
}

}  // namespace

GamepadInput::GamepadInput() {
  // The participant's eyes are on an OpenCV window SDL does not own: take events regardless.
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) != 0) {
    throw std::runtime_error(std::string("no gamepad: SDL's game-controller subsystem failed: ") +
                             SDL_GetError());
  }
  const int count = SDL_NumJoysticks();
  std::string unmapped;
  for (int i = 0; i < count && controller_ == nullptr; ++i) {
    if (!SDL_IsGameController(i)) {
      const char* joystick = SDL_JoystickNameForIndex(i);
      unmapped += std::string(unmapped.empty() ? "" : ", ") + "'" +
                  (joystick != nullptr ? joystick : "unnamed") + "'";
      continue;
    }
    Open(i);
  }
  if (controller_ == nullptr) {
    SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
    throw std::runtime_error(
        count == 0 ? "no gamepad: SDL finds no joystick or gamepad; plug one in (USB or "
                     "Bluetooth) and try again, or use --arm mouse"
                   : "no gamepad: SDL finds " + std::to_string(count) +
                         " joystick(s) its game-controller database does not map (" + unmapped +
                         "); add a mapping with SDL_GAMECONTROLLERCONFIG or use --arm mouse");
  }
}

bool GamepadInput::Open(int device_index) {
  SDL_GameController* controller = SDL_GameControllerOpen(device_index);
  if (controller == nullptr) return false;
  if (controller_ != nullptr)
    SDL_GameControllerClose(static_cast<SDL_GameController*>(controller_));
  controller_ = controller;
  instance_id_ = SDL_JoystickInstanceID(SDL_GameControllerGetJoystick(controller));
  const char* name = SDL_GameControllerName(controller);
  name_ = name != nullptr ? name : "unnamed gamepad";
  reading_.connected = true;
  reading_.axis = AxisFraction(SDL_GameControllerGetAxis(controller, SDL_CONTROLLER_AXIS_LEFTX));
  lost_.reset();
  return true;
}

GamepadInput::~GamepadInput() {
  if (controller_ != nullptr)
    SDL_GameControllerClose(static_cast<SDL_GameController*>(controller_));
  SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  // SDL keeps per-thread state for the thread that polled (the station's session thread ends
  // with its session): freed here, on that thread.
  SDL_TLSCleanup();
}

GamepadReading GamepadInput::Poll() {
  SDL_Event event;
  while (SDL_PollEvent(&event) != 0) {
    switch (event.type) {
      case SDL_CONTROLLERAXISMOTION:
        if (event.caxis.which == instance_id_ && event.caxis.axis == SDL_CONTROLLER_AXIS_LEFTX) {
          reading_.axis = AxisFraction(event.caxis.value);
          ++reading_.events;
        }
        break;
      case SDL_CONTROLLERDEVICEADDED:
        // A pad plugged in while none is: the participant's again (for `which`, SDL gives the
        // device index here, the instance id in the other events). SDL also announces the pads
        // present at start; with one open, those and any second pad are left alone.
        if (!reading_.connected && SDL_IsGameController(event.cdevice.which) &&
            Open(event.cdevice.which)) {
          ++reading_.events;
        }
        break;
      case SDL_CONTROLLERDEVICEREMOVED:
        if (event.cdevice.which == instance_id_ && reading_.connected) {
          reading_.connected = false;
          reading_.axis = 0.0;
          ++reading_.events;
          lost_ = "gamepad '" + name_ + "' was disconnected";
        }
        break;
      default:
        break;
    }
  }
  return reading_;
}

}  // namespace hsc::ui
