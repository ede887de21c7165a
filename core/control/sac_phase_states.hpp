#pragma once

// The states at which SAC is active, recorded from closed-loop swing-ups of the nominal
// controller: the workload of the filter decision budget (ARCHITECTURE §9), shared by
// `hsc check-timing` and the core benchmark. Deterministic for a seed.

#include <cstdint>
#include <random>
#include <vector>

#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core {

/// A trial's random start: θ uniform in (−π, π], θ̇ in [−2, 2], x_c in [−1, 1], ẋ_c = 0.
State RandomTrialStart(std::mt19937& rng);

struct SacPhaseStates {
  std::vector<State> states;
  /// True where a new swing-up begins: reset the controller (or filter) before that state so
  /// that its warm start is the one it had live.
  std::vector<bool> segment_start;
};

/// From `starts` starts (the hanging state, then random trial starts, then perturbed
/// near-upright states, in the proportions 1 : 15 : 8), the closed-loop states of the nominal
/// controller (defaults, paper coupling) until LQR first takes over, at most 30 s each.
SacPhaseStates RecordSacPhaseStates(int starts = 24, std::uint32_t seed = 1234);

}  // namespace hsc::core
