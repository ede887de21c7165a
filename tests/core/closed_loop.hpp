#pragma once

// Closed-loop simulation helpers shared by the core tests and the benchmark: the plant is the
// model's own RK4 (std::sin/std::cos, one step per filter period), independent of the horizon
// integrator the controllers use.

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/control/sac_phase_states.hpp"
#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core::testing {

/// A start as in the issue: θ uniform in (−π, π], θ̇ in [−2, 2], x_c in [−1, 1], ẋ_c = 0.
inline State RandomStart(std::mt19937& rng) {
  return RandomTrialStart(rng);
}

/// One tick of a closed-loop run.
struct Tick {
  State x;
  double u_c;
  ControllerMode mode;
};

/// Runs the reset controller from x0 for `ticks` filter periods, u_c applied to the plant.
inline std::vector<Tick> RunClosedLoop(NominalController& controller, const State& x0, int ticks) {
  const NominalControllerParams& params = controller.params();
  controller.Reset();
  std::vector<Tick> run;
  run.reserve(ticks);
  State x = x0;
  for (int k = 0; k < ticks; ++k) {
    const double u = controller.Step(x);
    run.push_back({x, u, controller.mode()});
    x = Rk4Step(params.model, x, u, params.period_s);
  }
  return run;
}

}  // namespace hsc::core::testing
