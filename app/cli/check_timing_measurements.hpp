#pragma once

// The measurements of `hsc check-timing` (ARCHITECTURE §9), one source file each: each appends
// its figure(s) to `figures`, with their budgets from `budgets`, in the order they are reported.

#include <map>
#include <string>
#include <vector>

#include "hsc/app/cli/check_timing_command.hpp"
#include "hsc/app/cli/check_timing_figure.hpp"

namespace hsc::app::check_timing {

using Budgets = std::map<std::string, TimingBudget>;

/// Latency and heap allocations of `SharedControl::Decide` (MIG, SAC + MIG, SAC + OCIP) over the
/// recorded SAC-phase states (check_timing_decisions.cpp).
void MeasureDecisionFigures(const CheckTimingOptions& o, const Budgets& budgets,
                            std::vector<Figure>* figures);
/// The draw time of the 1280×720 participant trial screen (check_timing_frame.cpp).
void MeasureFrameFigure(const CheckTimingOptions& o, const Budgets& budgets,
                        std::vector<Figure>* figures);
/// One second of samples committed, and a trial closed, in a temporary database removed
/// afterwards (check_timing_storage.cpp).
void MeasureStorageFigures(const CheckTimingOptions& o, const Budgets& budgets,
                           std::vector<Figure>* figures);
/// Lockstep steps to a real nact3d-device next to a bare Fast DDS ping-pong of the same sizes
/// with `hsc dds-echo` (check_timing_dds.cpp).
void MeasureDdsFigure(const CheckTimingOptions& o, const Budgets& budgets,
                      std::vector<Figure>* figures);
/// The 1 kHz device loop's period error next to a bare `clock_nanosleep` loop on the same
/// thread (check_timing_loop.cpp).
void MeasureLoopFigure(const CheckTimingOptions& o, const Budgets& budgets,
                       std::vector<Figure>* figures);

}  // namespace hsc::app::check_timing
