#include "hsc/app/timing/decision_timing.hpp"

#include <chrono>
#include <random>

#include "hsc/app/timing/allocation_counter.hpp"

namespace hsc::timing {

DecisionTiming MeasureDecisions(const core::SharedControlParams& params,
                                const core::SacPhaseStates& recorded, std::size_t decisions) {
  DecisionTiming result;
  const std::size_t states = recorded.states.size();
  if (states == 0) return result;
  core::SharedControl filter(params);
  std::mt19937 rng(7);
  std::normal_distribution<double> input(0.0, 6.0);
  std::vector<double> inputs(4096);
  for (double& u : inputs) u = input(rng);
  result.durations_us.reserve(decisions);

  // Warm-up: the first swing-up, unmeasured.
  for (std::size_t i = 0; i < states; ++i) {
    if (i > 0 && recorded.segment_start[i]) break;
    if (recorded.segment_start[i]) filter.Reset();
    filter.Decide(recorded.states[i], inputs[i % inputs.size()]);
  }

  for (std::size_t k = 0; k < decisions; ++k) {
    const std::size_t i = k % states;
    if (i == 0 || recorded.segment_start[i]) filter.Reset();
    const AllocationStats before = ThreadAllocationStats();
    const auto begin = std::chrono::steady_clock::now();
    const core::Decision d = filter.Decide(recorded.states[i], inputs[i % inputs.size()]);
    const auto end = std::chrono::steady_clock::now();
    const AllocationStats after = ThreadAllocationStats();
    result.allocations += after.allocations - before.allocations;
    result.durations_us.push_back(std::chrono::duration<double, std::micro>(end - begin).count());
    result.non_sac += d.controller_evaluated && d.controller_mode != core::ControllerMode::kSac;
  }
  return result;
}

}  // namespace hsc::timing
