#pragma once

// The default population of synthetic participants (device/README.md, "Calibration"): whose
// skill a simulated study draws for each person it enrols, and the seeds of each person's
// randomness. Everything derives from (study seed, participant index), so a participant's
// draws do not depend on how many others there are or in which order they run.

#include <cstdint>
#include <string_view>

namespace hsc::device {

/// Skill ~ Normal(mean, sd) truncated to [min, max] (redrawn until inside).
struct PopulationParams {
  double skill_mean = 0.27;
  double skill_sd = 0.12;
  double skill_min = 0.05;
  double skill_max = 0.95;
};

/// The cohort a simulated study of a shipped protocol draws from (device/README.md,
/// "Calibration"): fitted per study on its unassisted data; the default population for any
/// other protocol id.
PopulationParams CohortFor(std::string_view protocol_id);

/// @throws std::invalid_argument naming the field unless 0 ≤ min < max ≤ 1, sd ≥ 0 and the
///         mean lies in [min, max].
void Validate(const PopulationParams& params);

/// A well-mixed 64-bit value of (seed, index, stream) (splitmix64 over the three).
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

/// The skill of participant `index` (0-based) of a population drawn with `seed`.
double DrawSkill(const PopulationParams& params, std::uint64_t seed, std::uint64_t index);

/// The seed of participant `index`'s participant model (its perception and motor noise).
std::uint64_t ParticipantModelSeed(std::uint64_t seed, std::uint64_t index);

}  // namespace hsc::device
