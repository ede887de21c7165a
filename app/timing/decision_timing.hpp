#pragma once

// Latency and heap allocations of one filter decision (SharedControl::Decide) at states where
// SAC is active (ARCHITECTURE §9: median ≤ 50 µs, p99.9 ≤ 250 µs, zero allocations), for
// `hsc check-timing`. The recorded swing-ups are replayed in order through the filter, reset
// at the start of each, so that the warm start is the one it had live.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hsc/core/control/sac_phase_states.hpp"
#include "hsc/core/filter/shared_control.hpp"

namespace hsc::timing {

struct DecisionTiming {
  std::vector<double> durations_us;  ///< One per measured decision, in order.
  std::uint64_t allocations = 0;     ///< Heap allocations inside the measured Decide calls.
  std::size_t non_sac = 0;           ///< Decisions whose controller was not in SAC mode.
};

/// Replays the first swing-up once unmeasured (warm-up), then `decisions` measured decisions,
/// going through the recorded states in order (and round again from the first when there are
/// fewer), with user inputs drawn from N(0, 6²) m/s² (fixed seed). Each Decide is timed with
/// the steady clock; the allocation counter (allocation_counter.hpp) is read around it,
/// outside the timed interval. No decision when `recorded` is empty.
DecisionTiming MeasureDecisions(const core::SharedControlParams& params,
                                const core::SacPhaseStates& recorded, std::size_t decisions);

}  // namespace hsc::timing
