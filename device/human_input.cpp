#include "hsc/device/human_input.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hsc::device {

const char* HumanInputKindName(HumanInputKind kind) {
  return kind == HumanInputKind::kGamepad ? "gamepad" : "mouse";
}

std::string CheckHumanInputParams(const HumanInputParams& p) {
  std::ostringstream why;
  auto in = [](double v, double lo, double hi, bool open_lo) {
    return std::isfinite(v) && (open_lo ? v > lo : v >= lo) && v <= hi;
  };
  if (p.kind == HumanInputKind::kMouse) {
    if (!in(p.spring_npm, 0.0, 5000.0, true)) {
      why << "spring=" << p.spring_npm << ": expected N/m in (0, 5000]";
    } else if (!in(p.damping_nspm, 0.0, 1000.0, false)) {
      why << "damping=" << p.damping_nspm << ": expected N·s/m in [0, 1000]";
    }
  } else if (p.kind == HumanInputKind::kGamepad) {
    if (!in(p.full_force_n, 0.0, 200.0, true)) {
      why << "force=" << p.full_force_n << ": expected N in (0, 200]";
    } else if (!in(p.dead_zone, 0.0, 0.9, false)) {
      why << "deadzone=" << p.dead_zone << ": expected a fraction in [0, 0.9]";
    }
  } else {
    why << "unknown input device kind";
  }
  return why.str();
}

std::string HumanInputSpec(const HumanInputParams& p) {
  std::ostringstream text;
  text.precision(17);
  if (p.kind == HumanInputKind::kGamepad) {
    text << "gamepad:force=" << p.full_force_n << ",deadzone=" << p.dead_zone;
  } else {
    text << "mouse:spring=" << p.spring_npm << ",damping=" << p.damping_nspm;
  }
  return text.str();
}

double HumanInputForce(const HumanInputParams& params, const HandleInput* input, double position_m,
                       double velocity_mps) {
  if (input == nullptr || !input->present) return 0.0;
  if (params.kind == HumanInputKind::kMouse) {
    if (!std::isfinite(input->pointer_m)) return 0.0;
    return params.spring_npm * (input->pointer_m - position_m) - params.damping_nspm * velocity_mps;
  }
  if (!std::isfinite(input->axis)) return 0.0;
  const double axis = std::clamp(input->axis, -1.0, 1.0);
  const double magnitude = std::abs(axis);
  if (magnitude <= params.dead_zone) return 0.0;
  // Rescaled past the dead zone so the force starts from zero at its edge.
  const double push = (magnitude - params.dead_zone) / (1.0 - params.dead_zone);
  return std::copysign(push * params.full_force_n, axis);
}

HumanInputParticipant::HumanInputParticipant(const HumanInputParams& params, HandleInputSlot* slot)
    : params_(params), slot_(slot) {
  const std::string problem = CheckHumanInputParams(params);
  if (!problem.empty()) throw std::invalid_argument("human input " + problem);
  if (slot == nullptr) throw std::invalid_argument("human input: this device has no input slot");
}

Vec3 HumanInputParticipant::HandleForce(const HandleState& handle) {
  if (slot_->ReadNewest(&newest_)) has_input_ = true;
  if (has_input_ && newest_.seq != counted_seq_) {
    counted_seq_ = newest_.seq;
    const double value = params_.kind == HumanInputKind::kMouse ? newest_.pointer_m : newest_.axis;
    if (newest_.present && !std::isfinite(value)) invalid_.fetch_add(1, std::memory_order_relaxed);
  }
  const double force = HumanInputForce(params_, has_input_ ? &newest_ : nullptr,
                                       handle.position_m[0], handle.velocity_mps[0]);
  return {force, 0.0, 0.0};
}

}  // namespace hsc::device
