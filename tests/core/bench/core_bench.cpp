// hsc_core_bench: the filter tick's cost at states where SAC is active (swing-ups from random
// starts and from perturbed near-upright states), replayed in order through a reset controller
// so that its warm start is the one it had live. Each benchmark reports the per-call median and
// p99.9 (µs) besides Google Benchmark's mean. Run with --benchmark_format=json for a record.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/control/sac_phase_states.hpp"
#include "hsc/core/filter/shared_control.hpp"

namespace hsc::core {
namespace {

using RecordedStates = SacPhaseStates;

// SAC-phase segments: from each start, the closed-loop states until LQR first takes over.
const RecordedStates& SacPhaseStatesOnce() {
  static const RecordedStates recorded = RecordSacPhaseStates();
  return recorded;
}

void ReportLatencies(benchmark::State& state, std::vector<double>& durations_us,
                     int non_sac_ticks) {
  std::sort(durations_us.begin(), durations_us.end());
  if (durations_us.empty()) return;
  const auto at = [&](double q) {
    return durations_us[std::min(durations_us.size() - 1,
                                 static_cast<std::size_t>(q * durations_us.size()))];
  };
  state.counters["median_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["p999_us"] = at(0.999);
  state.counters["states"] = static_cast<double>(SacPhaseStatesOnce().states.size());
  state.counters["non_sac_ticks"] = non_sac_ticks;
}

void BM_SacStep(benchmark::State& state) {
  const RecordedStates& recorded = SacPhaseStatesOnce();
  NominalController controller(NominalControllerDefaults());
  std::vector<double> durations;
  durations.reserve(1 << 20);
  std::size_t i = 0;
  int non_sac = 0;
  for (auto _ : state) {
    if (recorded.segment_start[i]) controller.Reset();
    const auto begin = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(controller.Step(recorded.states[i]));
    const auto end = std::chrono::steady_clock::now();
    if (durations.size() < durations.capacity()) {
      durations.push_back(std::chrono::duration<double, std::micro>(end - begin).count());
    }
    non_sac += controller.mode() != ControllerMode::kSac;
    i = (i + 1) % recorded.states.size();
  }
  ReportLatencies(state, durations, non_sac);
}

void RunDecisions(benchmark::State& state, const SharedControlParams& params) {
  const RecordedStates& recorded = SacPhaseStatesOnce();
  SharedControl filter(params);
  std::mt19937 rng(7);
  std::normal_distribution<double> input(0.0, 6.0);
  std::vector<double> inputs(4096);
  for (double& u : inputs) u = input(rng);
  std::vector<double> durations;
  durations.reserve(1 << 20);
  std::size_t i = 0;
  int non_sac = 0;
  for (auto _ : state) {
    if (recorded.segment_start[i]) filter.Reset();
    const auto begin = std::chrono::steady_clock::now();
    const Decision d = filter.Decide(recorded.states[i], inputs[i % inputs.size()]);
    benchmark::DoNotOptimize(d);
    const auto end = std::chrono::steady_clock::now();
    if (durations.size() < durations.capacity()) {
      durations.push_back(std::chrono::duration<double, std::micro>(end - begin).count());
    }
    non_sac += d.controller_mode != ControllerMode::kSac;
    i = (i + 1) % recorded.states.size();
  }
  ReportLatencies(state, durations, non_sac);
}

SharedControlParams Criterion(CriterionKind kind, MigNominal nominal) {
  SharedControlParams params;
  params.controller = NominalControllerDefaults();
  params.criterion.kind = kind;
  params.criterion.mig_nominal = nominal;
  return params;
}

// MIG zero alone, as a MIG set decides: the controller does not run (nothing uses u_c); with
// the OCIP shadow below it does, and the MIG's nominal goes in the lane beside SAC's (SAC + MIG).
void BM_MigDecision(benchmark::State& state) {
  RunDecisions(state, Criterion(CriterionKind::kMig, MigNominal::kZero));
}

void BM_MigControllerDecision(benchmark::State& state) {
  RunDecisions(state, Criterion(CriterionKind::kMig, MigNominal::kController));
}

void BM_OcipDecision(benchmark::State& state) {
  RunDecisions(state, Criterion(CriterionKind::kOcip, MigNominal::kZero));
}

void BM_MigDecisionWithOcipShadow(benchmark::State& state) {
  SharedControlParams params = Criterion(CriterionKind::kMig, MigNominal::kZero);
  params.shadow.kind = CriterionKind::kOcip;
  RunDecisions(state, params);
}

BENCHMARK(BM_SacStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MigDecision)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MigControllerDecision)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OcipDecision)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MigDecisionWithOcipShadow)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hsc::core

BENCHMARK_MAIN();
