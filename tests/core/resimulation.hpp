#pragma once

// An independent re-simulation of a horizon's state cost: the model's RK4 (std::sin/std::cos)
// with `substeps` steps per horizon step, the cost by the trapezoid rule on that finer grid.

#include <span>

#include "hsc/core/control/cost.hpp"
#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core::testing {

struct Resimulation {
  double cost = 0.0;          ///< ∫ l(x) dt + m(x(T)).
  bool crossed_down = false;  ///< θ passed ±π (the wrapped cost's kink) somewhere.
};

inline Resimulation Resimulate(const CartPendulumParams& model, const CostParams& cost,
                               const State& x0, std::span<const double> schedule, double step_s,
                               int substeps) {
  Resimulation result;
  const double h = step_s / substeps;
  State x = x0;
  double stage = StateCost(cost, x);
  for (double u : schedule) {
    for (int j = 0; j < substeps; ++j) {
      const State next = Rk4Step(model, x, u, h);
      // Rk4Step wraps θ: a jump of more than π means the step crossed ±π.
      if (std::abs(next[kTheta] - x[kTheta]) > 3.0) result.crossed_down = true;
      const double next_stage = StateCost(cost, next);
      result.cost += 0.5 * h * (stage + next_stage);
      stage = next_stage;
      x = next;
    }
  }
  result.cost += TerminalCost(cost, x);
  return result;
}

}  // namespace hsc::core::testing
