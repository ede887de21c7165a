#include "hsc/app/cli/participant_input.hpp"

#include <time.h>

#include <cstdio>
#include <stdexcept>

#include "hsc/app/cli/station.hpp"
#include "hsc/device/participant_spec.hpp"

namespace hsc::app {

namespace {

std::int64_t MonotonicNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

}  // namespace

std::optional<device::HumanInputParams> ParseArm(const std::string& text) {
  if (text.empty() || text == "robot") return std::nullopt;
  if (text.rfind("mouse", 0) != 0 && text.rfind("gamepad", 0) != 0) {
    throw CommandError("--arm '" + text +
                       "': expected robot, mouse or gamepad (optionally with parameters, e.g. "
                       "mouse:spring=200,damping=40 or gamepad:force=12,deadzone=0.1)");
  }
  try {
    const device::ParticipantSpec spec = device::ParseParticipantSpec(text);
    if (spec.kind != device::ParticipantKind::kHumanInput) throw std::invalid_argument(text);
    return spec.human;
  } catch (const std::invalid_argument& e) {
    throw CommandError("--arm: " + std::string(e.what()));
  }
}

ParticipantInput::ParticipantInput(const device::HumanInputParams& params, double k_cart)
    : params_(params), k_cart_(k_cart) {
  if (params.kind == device::HumanInputKind::kGamepad) {
    try {
      gamepad_ = std::make_unique<ui::GamepadInput>();
    } catch (const std::runtime_error& e) {
      throw CommandError("--arm gamepad: " + std::string(e.what()));
    }
  }
}

ParticipantInput::~ParticipantInput() = default;

ParticipantInputReading ParticipantInput::Read(ui::WindowSink* participant_window,
                                               const ui::SceneGeometry& geometry) {
  if (gamepad_ || participant_window == nullptr) return Read(std::nullopt, geometry);
  return Read(participant_window->Pointer(), geometry);
}

ParticipantInputReading ParticipantInput::Read(const std::optional<ui::PixelPoint>& pointer,
                                               const ui::SceneGeometry& geometry) {
  ParticipantInputReading reading;
  reading.input.seq = ++seq_;
  if (gamepad_) {
    const ui::GamepadReading pad = gamepad_->Poll();
    reading.input.present = pad.connected;
    reading.input.axis = pad.axis;
  } else if (pointer) {
    const double cart_m = ui::CartPositionAtPixelX(geometry, pointer->x);
    reading.input.present = true;
    reading.input.pointer_m = cart_m / k_cart_;
    reading.hand_cart_m = cart_m;
  }
  reading.input.read_ns = MonotonicNs();
  present_ = reading.input.present;
  read_ = true;
  return reading;
}

std::string ParticipantInput::Describe() const {
  char text[96];
  if (gamepad_) {
    std::snprintf(text, sizeof text, "gamepad (%.0f N)%s", params_.full_force_n,
                  present_ ? "" : " - UNPLUGGED");
  } else {
    std::snprintf(text, sizeof text, "mouse (%.0f N/m)%s", params_.spring_npm,
                  read_ && !present_ ? " - pointer out" : "");
  }
  return text;
}

std::string ParticipantInput::DescribeInFull() const {
  char text[256];
  if (gamepad_) {
    std::snprintf(text, sizeof text,
                  "gamepad '%s' (left stick, %.0f N at full deflection, dead zone %.2f)",
                  gamepad_->name().c_str(), params_.full_force_n, params_.dead_zone);
  } else {
    std::snprintf(text, sizeof text,
                  "mouse over the participant window (spring %.0f N/m, damping %.0f N s/m)",
                  params_.spring_npm, params_.damping_nspm);
  }
  return text;
}

std::optional<std::string> ParticipantInput::lost() const {
  if (gamepad_) return gamepad_->lost();
  return std::nullopt;
}

}  // namespace hsc::app
