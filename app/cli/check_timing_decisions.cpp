#include "hsc/app/cli/check_timing_measurements.hpp"

#include <cstdint>
#include <utility>

#include "hsc/app/timing/decision_timing.hpp"
#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/control/sac_phase_states.hpp"

namespace hsc::app::check_timing {
namespace {

core::SharedControlParams Criterion(core::CriterionKind kind) {
  core::SharedControlParams params;
  params.controller = core::NominalControllerDefaults();
  params.criterion.kind = kind;
  params.criterion.mig_nominal = core::MigNominal::kZero;
  return params;
}

}  // namespace

void MeasureDecisionFigures(const CheckTimingOptions& o,
                            const std::map<std::string, TimingBudget>& budgets,
                            std::vector<Figure>* figures) {
  const core::SacPhaseStates recorded = core::RecordSacPhaseStates();
  for (const auto& [label, kind] : {std::pair{"mig", core::CriterionKind::kMig},
                                    std::pair{"ocip", core::CriterionKind::kOcip}}) {
    timing::DecisionTiming t =
        timing::MeasureDecisions(Criterion(kind), recorded, static_cast<std::size_t>(o.decisions));
    const auto decisions = static_cast<std::int64_t>(t.durations_us.size());
    const std::string base = std::string("decision_") + label;
    const std::string note = std::to_string(t.durations_us.size()) + " decisions (SAC + " +
                             (kind == core::CriterionKind::kMig ? "MIG" : "OCIP") + ") at " +
                             std::to_string(recorded.states.size()) +
                             " SAC-phase states of 24 swing-ups, replayed in order";
    const auto stats = Stats(t.durations_us, 1.0, true);
    for (const char* suffix : {"_median", "_p999"}) {
      Figure f;
      f.name = base + suffix;
      f.unit = "us";
      f.stats = stats;
      f.counts = {{"decisions", decisions}, {"non_sac", static_cast<std::int64_t>(t.non_sac)}};
      f.budget = budgets.at(f.name);
      f.note = note;
      figures->push_back(f);
    }
    Figure a;
    a.name = base + "_allocations";
    a.unit = "allocations";
    a.counts = {{"count", static_cast<std::int64_t>(t.allocations)}, {"decisions", decisions}};
    a.budget = budgets.at(a.name);
    a.note = "heap allocations inside Decide";
    figures->push_back(a);
  }
}

}  // namespace hsc::app::check_timing
