// The display loop with a person's gamepad (app/cli/session_display, ParticipantInput): SDL's
// virtual joystick through SDL's own event handling, the session runner and the in-process
// device in real time. A pad pulled out mid-trial aborts the trial with that reason; the runner
// waits for the operator, with the device holding the arm.

#include <SDL.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "hsc/app/cli/demo_command.hpp"
#include "hsc/app/cli/play_command.hpp"
#include "hsc/app/cli/session_display.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/device/in_process_device_link.hpp"
#include "hsc/protocols/protocol_loader.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app {
namespace {

using std::chrono::milliseconds;

class VirtualPad {
 public:
  VirtualPad() {
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) != 0) throw std::runtime_error(SDL_GetError());
    index_ = SDL_JoystickAttachVirtual(SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX,
                                       SDL_CONTROLLER_BUTTON_MAX, 0);
    joystick_ = SDL_JoystickOpen(index_);
    if (joystick_ == nullptr) throw std::runtime_error(SDL_GetError());
  }
  ~VirtualPad() {
    Unplug();
    SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  }
  void SetLeftX(Sint16 value) { SDL_JoystickSetVirtualAxis(joystick_, 0, value); }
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

// Keeps each trial's end and the inputs of its ticks.
class EndSink final : public TrialSink {
 public:
  void BeginTrial(const TrialBegin&) override { started = true; }
  bool Push(const TickRecord& record) override {
    if (std::abs(record.u_user) > max_u_user) max_u_user = std::abs(record.u_user);
    return true;
  }
  void EndTrial(const TrialEnd& end) override {
    std::lock_guard lock(mutex);
    status = end.status;
    reason = end.reason;
    end.samples->in_use = false;
  }
  std::atomic<bool> started{false};
  std::atomic<double> max_u_user{0.0};
  std::mutex mutex;
  std::optional<core::TrialStatus> status;
  std::string reason;
};

TEST(SessionDisplayInputFaults, APadPulledOutMidTrialAbortsTheTrialWithThatReason) {
  VirtualPad pad;
  pad.SetLeftX(20000);  // pushing right from the start
  protocols::Protocol protocol =
      protocols::LoadProtocolFile((AssetsDir() / "protocols" / "demo.json").string());
  SessionPlan plan = PracticePlan(protocol);
  plan.timings.countdown_s = 0.5;
  plan.timings.trial_s = 20.0;
  device::HumanInputParams params;
  params.kind = device::HumanInputKind::kGamepad;
  ParticipantInput input(params, protocol.task.cart_per_arm);
  device::DeviceHostOptions host;
  host.config.task = protocol.controller.model;
  host.config.k_cart = protocol.task.cart_per_arm;
  host.participant_spec = device::HumanInputSpec(params);
  device::InProcessDeviceLink link(host);
  EndSink sink;
  RunnerOptions options;
  options.scripted = true;
  options.setup.participant_spec = host.participant_spec;
  SessionRunner runner(plan, link, sink, options);

  const hsc::test::TempDir frames("hsc-pad-frames");
  DisplayLoopOptions display;
  display.mode = DisplayMode::kOffscreen;
  display.frames_dir = frames.path();
  display.input = &input;
  display.input_link = &link;
  std::atomic<bool> runner_done{false};
  std::atomic<bool> quit{false};
  std::optional<SessionResult> result;
  std::thread filter([&] {
    result = runner.Run();
    runner_done = true;
  });
  // The operator: pulls the pad out one second into the trial, then quits (no new pad).
  std::thread person([&] {
    while (!sink.started.load() && !runner_done.load())
      std::this_thread::sleep_for(milliseconds(5));
    std::this_thread::sleep_for(milliseconds(1000));
    pad.Unplug();
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < until) {
      {
        std::lock_guard lock(sink.mutex);
        if (sink.status) break;
      }
      std::this_thread::sleep_for(milliseconds(5));
    }
    quit = true;
  });
  RunDisplayLoop(runner, display, runner_done, quit);
  person.join();
  filter.join();

  EXPECT_GT(sink.max_u_user.load(), 1.0) << "the pad pushed the cart before it was pulled out";
  std::lock_guard lock(sink.mutex);
  ASSERT_TRUE(sink.status.has_value());
  EXPECT_EQ(*sink.status, core::TrialStatus::kAborted);
  EXPECT_NE(sink.reason.find("input device lost: gamepad '"), std::string::npos) << sink.reason;
  EXPECT_NE(sink.reason.find("was disconnected"), std::string::npos) << sink.reason;
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->final_state, RunnerState::kQuit) << "the session waited, then was quit";
  EXPECT_EQ(result->trials_aborted, 1);
  EXPECT_EQ(input.Describe(), "gamepad (12 N) - UNPLUGGED");
}

TEST(SessionDisplayInputFaults, NoPadIsRefusedBeforeAnythingRuns) {
  SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER);
  const int joysticks = SDL_NumJoysticks();
  SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  if (joysticks != 0) GTEST_SKIP() << "this machine has a joystick plugged in";
  device::HumanInputParams params;
  params.kind = device::HumanInputKind::kGamepad;
  try {
    ParticipantInput input(params, 10.0);
    FAIL() << "opened a pad";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("--arm gamepad: no gamepad: SDL finds no joystick"),
              std::string::npos)
        << e.what();
  }
}

TEST(SessionDisplayInputFaults, BadArmValuesAreRefusedNamingWhatWasExpected) {
  EXPECT_FALSE(ParseArm("robot").has_value());
  EXPECT_EQ(ParseArm("mouse:spring=150")->spring_npm, 150.0);
  try {
    ParseArm("trackball");
    FAIL();
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("expected robot, mouse or gamepad"), std::string::npos);
  }
  try {
    ParseArm("gamepad:force=-3");
    FAIL();
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("force=-3: expected N in (0, 200]"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hsc::app
