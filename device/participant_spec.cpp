#include "hsc/device/participant_spec.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "hsc/device/replay_participant.hpp"
#include "hsc/device/synthetic_participant.hpp"

namespace hsc::device {

namespace {

[[noreturn]] void Refuse(std::string_view text, const std::string& what) {
  throw std::invalid_argument("participant spec \"" + std::string(text) + "\": " + what);
}

// "KEY=NUMBER,…" into the human input parameters the keys name.
void ParseHumanInput(std::string_view text, std::string_view rest, HumanInputParams* params) {
  const bool mouse = params->kind == HumanInputKind::kMouse;
  const char* keys = mouse ? "spring or damping" : "force or deadzone";
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) {
      Refuse(text, "\"" + std::string(item) + "\": expected key=value (" + keys + ")");
    }
    const std::string_view key = item.substr(0, eq);
    const std::string value(item.substr(eq + 1));
    std::size_t used = 0;
    double number = std::nan("");
    try {
      number = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != value.size() || value.empty()) {
      Refuse(text, std::string(key) + "=" + value + ": expected a number");
    }
    if (mouse && key == "spring") {
      params->spring_npm = number;
    } else if (mouse && key == "damping") {
      params->damping_nspm = number;
    } else if (!mouse && key == "force") {
      params->full_force_n = number;
    } else if (!mouse && key == "deadzone") {
      params->dead_zone = number;
    } else {
      Refuse(text, "unknown key \"" + std::string(key) + "\": expected " + keys);
    }
  }
  const std::string problem = CheckHumanInputParams(*params);
  if (!problem.empty()) Refuse(text, problem);
}

}  // namespace

ParticipantSpec ParseParticipantSpec(std::string_view text) {
  ParticipantSpec spec;
  if (text == "none") return spec;
  for (const HumanInputKind kind : {HumanInputKind::kMouse, HumanInputKind::kGamepad}) {
    const std::string_view name = HumanInputKindName(kind);
    if (text.substr(0, name.size()) != name) continue;
    std::string_view rest = text.substr(name.size());
    if (!rest.empty() && rest.front() != ':') break;
    spec.kind = ParticipantKind::kHumanInput;
    spec.human.kind = kind;
    if (!rest.empty()) rest.remove_prefix(1);
    ParseHumanInput(text, rest, &spec.human);
    return spec;
  }
  constexpr std::string_view kSynthetic = "synthetic";
  constexpr std::string_view kReplay = "replay:";
  if (text.substr(0, kReplay.size()) == kReplay) {
    spec.kind = ParticipantKind::kReplay;
    spec.file = std::string(text.substr(kReplay.size()));
    if (spec.file.empty()) Refuse(text, "expected a file name after \"replay:\"");
    return spec;
  }
  if (text.substr(0, kSynthetic.size()) == kSynthetic) {
    spec.kind = ParticipantKind::kSynthetic;
    std::string_view rest = text.substr(kSynthetic.size());
    if (rest.empty()) return spec;
    if (rest.front() != ':') Refuse(text, "expected \"synthetic:skill=S,seed=N\"");
    rest.remove_prefix(1);
    while (!rest.empty()) {
      const std::size_t comma = rest.find(',');
      const std::string_view item = rest.substr(0, comma);
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      const std::size_t eq = item.find('=');
      if (eq == std::string_view::npos) {
        Refuse(text, "\"" + std::string(item) + "\": expected key=value (skill or seed)");
      }
      const std::string_view key = item.substr(0, eq);
      const std::string value(item.substr(eq + 1));
      if (key == "skill") {
        std::size_t used = 0;
        double skill = std::nan("");
        try {
          skill = std::stod(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != value.size() || value.empty() || !(skill >= 0.0 && skill <= 1.0)) {
          Refuse(text, "skill=" + value + ": expected a number in [0, 1]");
        }
        spec.skill = skill;
      } else if (key == "seed") {
        std::uint64_t seed = 0;
        const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), seed);
        if (error != std::errc{} || end != value.data() + value.size() || value.empty()) {
          Refuse(text, "seed=" + value + ": expected an unsigned integer");
        }
        spec.seed = seed;
      } else {
        Refuse(text, "unknown key \"" + std::string(key) + "\": expected skill or seed");
      }
    }
    return spec;
  }
  Refuse(text,
         "expected \"none\", \"synthetic:skill=S,seed=N\", \"replay:FILE\", "
         "\"mouse:spring=K,damping=C\" or \"gamepad:force=F,deadzone=Z\"");
}

std::unique_ptr<Participant> MakeParticipant(const ParticipantSpec& spec,
                                             const ParticipantContext& context) {
  switch (spec.kind) {
    case ParticipantKind::kNone:
      return std::make_unique<NoParticipant>();
    case ParticipantKind::kSynthetic:
      return std::make_unique<SyntheticParticipant>(context, spec.skill, spec.seed);
    case ParticipantKind::kReplay:
      return std::make_unique<ReplayParticipant>(ReplayParticipant::FromCsv(spec.file));
    case ParticipantKind::kHumanInput:
      return std::make_unique<HumanInputParticipant>(spec.human, context.handle_input);
  }
  return std::make_unique<NoParticipant>();
}

std::unique_ptr<Participant> MakeParticipant(std::string_view text,
                                             const ParticipantContext& context) {
  return MakeParticipant(ParseParticipantSpec(text), context);
}

ParticipantContext ParticipantContextFor(const DeviceConfig& config) {
  ParticipantContext context;
  context.period_s = config.period_s;
  context.effective_mass_kg = config.arm_mass_kg + config.inertia_kg;
  context.damping_nspm = config.damping_nspm;
  context.k_cart = config.k_cart;
  context.max_force_n = config.limits.max_force_n;
  context.task = config.task;
  return context;
}

}  // namespace hsc::device
