#include "hsc/app/cli/check_timing_measurements.hpp"

#include <cstdint>

#include "hsc/app/timing/decision_timing.hpp"
#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/control/sac_phase_states.hpp"

namespace hsc::app::check_timing {
namespace {

core::SharedControlParams Criterion(core::CriterionKind kind,
                                    core::CriterionKind shadow = core::CriterionKind::kNone) {
  core::SharedControlParams params;
  params.controller = core::NominalControllerDefaults();
  params.criterion.kind = kind;
  params.criterion.mig_nominal = core::MigNominal::kZero;
  params.shadow.kind = shadow;
  return params;
}

// What each decision figure times: a MIG set's decision as it runs (MIG `zero`: the controller
// does not run, nothing in the tick uses it), SAC + MIG (the same MIG with the controller beside
// it, as when an OCIP shadow needs u_c: ARCHITECTURE §9's SAC + MIG), and SAC + OCIP.
struct DecisionCase {
  const char* label;
  const char* what;
  core::SharedControlParams params;
};

}  // namespace

void MeasureDecisionFigures(const CheckTimingOptions& o,
                            const std::map<std::string, TimingBudget>& budgets,
                            std::vector<Figure>* figures) {
  const core::SacPhaseStates recorded = core::RecordSacPhaseStates();
  const DecisionCase cases[] = {
      {"mig", "MIG zero, the controller not run", Criterion(core::CriterionKind::kMig)},
      {"sac_mig", "SAC + MIG zero, with an OCIP shadow",
       Criterion(core::CriterionKind::kMig, core::CriterionKind::kOcip)},
      {"ocip", "SAC + OCIP", Criterion(core::CriterionKind::kOcip)},
  };
  for (const DecisionCase& c : cases) {
    timing::DecisionTiming t =
        timing::MeasureDecisions(c.params, recorded, static_cast<std::size_t>(o.decisions));
    const auto decisions = static_cast<std::int64_t>(t.durations_us.size());
    const std::string base = std::string("decision_") + c.label;
    const std::string note = std::to_string(t.durations_us.size()) + " decisions (" + c.what +
                             ") at " + std::to_string(recorded.states.size()) +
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
