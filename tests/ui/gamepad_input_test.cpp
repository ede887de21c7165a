// ui/gamepad_input: a gamepad through SDL's game-controller API, driven by SDL's virtual joystick
// (SDL_JoystickAttachVirtual) through SDL's own event handling, as a pad plugged in would be.

#include "hsc/ui/gamepad_input.hpp"

#include <SDL.h>
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "hsc/tests/ui/virtual_pad.hpp"

namespace hsc::ui {
namespace {

using test::VirtualPad;

// Polls until the reading satisfies `done` (SDL applies a virtual axis at its next update).
template <typename Done>
GamepadReading PollUntil(GamepadInput& pad, Done done) {
  GamepadReading reading = pad.Poll();
  for (int i = 0; i < 100 && !done(reading); ++i) {
    SDL_Delay(1);
    reading = pad.Poll();
  }
  return reading;
}

TEST(GamepadInput, TheLeftStickReachesTheReadingThroughSdlEvents) {
  VirtualPad virtual_pad;
  GamepadInput pad;
  EXPECT_FALSE(pad.name().empty());
  EXPECT_TRUE(pad.Poll().connected);
  virtual_pad.SetLeftX(16384);
  GamepadReading reading = PollUntil(pad, [](const GamepadReading& r) { return r.axis > 0.1; });
  EXPECT_TRUE(reading.connected);
  EXPECT_NEAR(reading.axis, 16384.0 / 32767.0, 1e-9);
  EXPECT_GT(reading.events, 0u);
  virtual_pad.SetLeftX(-32768);  // the int16 end beyond −32767 is still full deflection
  reading = PollUntil(pad, [](const GamepadReading& r) { return r.axis < -0.5; });
  EXPECT_EQ(reading.axis, -1.0);
}

TEST(GamepadInputFaults, APadPulledOutIsReportedAsLostAndReadsNoPush) {
  VirtualPad virtual_pad;
  GamepadInput pad;
  virtual_pad.SetLeftX(30000);
  PollUntil(pad, [](const GamepadReading& r) { return r.axis > 0.5; });
  ASSERT_FALSE(pad.lost().has_value());
  virtual_pad.Unplug();
  const GamepadReading reading =
      PollUntil(pad, [](const GamepadReading& r) { return !r.connected; });
  EXPECT_FALSE(reading.connected);
  EXPECT_EQ(reading.axis, 0.0);
  ASSERT_TRUE(pad.lost().has_value());
  EXPECT_NE(pad.lost()->find("was disconnected"), std::string::npos) << *pad.lost();
  EXPECT_NE(pad.lost()->find(pad.name()), std::string::npos);
}

TEST(GamepadInputFaults, APadPluggedInAfterTheLossIsTheParticipantsAgain) {
  auto first = std::make_unique<VirtualPad>();
  GamepadInput pad;
  first->Unplug();
  PollUntil(pad, [](const GamepadReading& r) { return !r.connected; });
  ASSERT_TRUE(pad.lost().has_value());
  VirtualPad second;
  second.SetLeftX(-20000);
  const GamepadReading reading =
      PollUntil(pad, [](const GamepadReading& r) { return r.connected && r.axis < -0.1; });
  EXPECT_TRUE(reading.connected);
  EXPECT_NEAR(reading.axis, -20000.0 / 32767.0, 1e-9) << "the new pad's stick";
  EXPECT_FALSE(pad.lost().has_value()) << *pad.lost();
}

TEST(GamepadInput, ASecondPadPluggedInBesideTheParticipantsIsLeftAlone) {
  VirtualPad participants;
  GamepadInput pad;
  participants.SetLeftX(10000);
  PollUntil(pad, [](const GamepadReading& r) { return r.axis > 0.1; });
  VirtualPad other;
  other.SetLeftX(-30000);
  // Long enough for SDL to deliver the second pad's arrival and stick (PollUntil's bound).
  const GamepadReading reading = PollUntil(pad, [](const GamepadReading& r) { return r.axis < 0; });
  EXPECT_NEAR(reading.axis, 10000.0 / 32767.0, 1e-9) << "still the participant's stick";
  participants.SetLeftX(-5000);
  EXPECT_NEAR(PollUntil(pad, [](const GamepadReading& r) { return r.axis < 0; }).axis,
              -5000.0 / 32767.0, 1e-9);
}

TEST(GamepadInputFaults, NoPadIsRefusedSayingWhatToDo) {
  SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER);
  const int joysticks = SDL_NumJoysticks();
  SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  if (joysticks != 0) GTEST_SKIP() << "this machine has a joystick plugged in";
  try {
    GamepadInput pad;
    FAIL() << "opened '" << pad.name() << "'";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no gamepad: SDL finds no joystick"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--arm mouse"), std::string::npos);
  }
}

}  // namespace
}  // namespace hsc::ui
