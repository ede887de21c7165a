#pragma once

// Participant models by name: the text of --participant and of the simulation-only
// DeviceControl kSetParticipantModel.
//   "none"                          nobody pushes
//   "synthetic:skill=S,seed=N"      SyntheticParticipant, S in [0, 1], N an unsigned integer
//                                   (either key may be left out: skill 0.5, seed 1)
//   "replay:FILE"                   ReplayParticipant of FILE's handle-force column (an
//                                   exported trial's `_device.csv`), from each trial's start
//   "mouse[:spring=K,damping=C]"    a person through the mouse pointer (device/human_input.hpp)
//   "gamepad[:force=F,deadzone=Z]"  a person through a gamepad's analog axis

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "hsc/device/device_config.hpp"
#include "hsc/device/human_input.hpp"
#include "hsc/device/participant.hpp"

namespace hsc::device {

enum class ParticipantKind : std::uint8_t { kNone, kSynthetic, kReplay, kHumanInput };

struct ParticipantSpec {
  ParticipantKind kind = ParticipantKind::kNone;
  double skill = 0.5;      ///< kSynthetic
  std::uint64_t seed = 1;  ///< kSynthetic
  std::string file;        ///< kReplay
  HumanInputParams human;  ///< kHumanInput
};

/// @throws std::invalid_argument naming the spec, the bad part and what was expected.
ParticipantSpec ParseParticipantSpec(std::string_view text);

/// Builds the model. @throws std::invalid_argument / std::runtime_error (replay file unreadable
/// or without a force column).
std::unique_ptr<Participant> MakeParticipant(const ParticipantSpec& spec,
                                             const ParticipantContext& context);
/// ParseParticipantSpec then MakeParticipant.
std::unique_ptr<Participant> MakeParticipant(std::string_view text,
                                             const ParticipantContext& context);

/// What a participant model knows of this device: tick, admittance, k_cart, the task.
ParticipantContext ParticipantContextFor(const DeviceConfig& config);

}  // namespace hsc::device
