#include "hsc/core/control/sac_phase_states.hpp"

#include <numbers>

#include "hsc/core/control/nominal_controller.hpp"

namespace hsc::core {

State RandomTrialStart(std::mt19937& rng) {
  std::uniform_real_distribution<double> theta(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-2.0, 2.0);
  std::uniform_real_distribution<double> cart(-1.0, 1.0);
  const double t = theta(rng);
  const double r = rate(rng);
  const double c = cart(rng);
  return State(WrapAngle(t), r, c, 0.0);
}

SacPhaseStates RecordSacPhaseStates(int starts, std::uint32_t seed) {
  SacPhaseStates r;
  const NominalControllerParams params = NominalControllerDefaults();
  NominalController controller(params);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> near(-0.5, 0.5);
  std::uniform_real_distribution<double> kick(-5.0, 5.0);
  const int random_end = (starts * 2) / 3;
  for (int start = 0; start < starts; ++start) {
    State x = start == 0           ? State(std::numbers::pi, 0.0, 0.0, 0.0)
              : start < random_end ? RandomTrialStart(rng)
                                   : State(near(rng), kick(rng), near(rng), kick(rng) * 0.3);
    controller.Reset();
    for (int k = 0; k < 30 * 60; ++k) {
      const double u = controller.Step(x);
      if (controller.mode() != ControllerMode::kSac) break;
      r.states.push_back(x);
      r.segment_start.push_back(k == 0);
      x = Rk4Step(params.model, x, u, params.period_s);
    }
  }
  return r;
}

}  // namespace hsc::core
