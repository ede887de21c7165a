#include "hsc/core/filter/mig_criterion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <tuple>
#include <vector>

#include "closed_loop.hpp"
#include "hsc/core/filter/criterion.hpp"
#include "resimulation.hpp"

namespace hsc::core {
namespace {

// ---- MIG against an independent nonlinear re-simulation of J ---------------------------------

struct MigCase {
  double mig;         ///< Criterion value for u1(t0) + δu.
  double central;     ///< [J(u1 + δu) − J(u1 − δu)] / 2.
  double error_full;  ///< |J(u1 + δu) − J(u1) − MIG(δu)|.
  double error_half;  ///< The same with δu / 2.
  double noise;       ///< Numerical noise of the re-simulated J.
  bool kink;          ///< A re-simulated horizon crossed θ = ±π.
  bool lqr;           ///< The controller was in LQR mode.
};

struct MigStats {
  int significant = 0;
  int sign_agrees = 0;
  int size_agrees = 0;
  int convergence_cases = 0;
  int converges = 0;

  void Add(const MigCase& c) {
    if (std::abs(c.central) > 10.0 * c.noise) {
      ++significant;
      if ((c.central > 0.0) == (c.mig > 0.0)) ++sign_agrees;
      if (std::abs(c.mig - c.central) <= 0.05 * std::abs(c.central)) ++size_agrees;
    }
    if (c.error_half > 10.0 * c.noise) {
      ++convergence_cases;
      const double ratio = c.error_full / c.error_half;
      if (ratio >= 3.0 && ratio <= 5.0) ++converges;
    }
  }
  std::string Describe() const {
    char text[200];
    std::snprintf(text, sizeof text,
                  "significant %d: sign %.2f %%, size within 5 %% %.2f %%; convergence cases %d: "
                  "ratio in [3, 5] %.2f %%",
                  significant, 100.0 * sign_agrees / std::max(1, significant),
                  100.0 * size_agrees / std::max(1, significant), convergence_cases,
                  100.0 * converges / std::max(1, convergence_cases));
    return text;
  }
};

constexpr int kSubsteps = 10;

// Re-simulated J for the plan's schedule with the first period's input replaced by u_first.
double ResimulatedCost(const NominalControllerParams& params, const State& x,
                       std::vector<double> schedule, int first, double u_first, double step_s,
                       bool* kink) {
  for (int k = 0; k < first; ++k) schedule[k] = u_first;
  const testing::Resimulation r =
      testing::Resimulate(params.model, params.cost, x, schedule, step_s, kSubsteps);
  *kink = *kink || r.crossed_down;
  return r.cost;
}

MigCase EvaluateCase(const NominalControllerParams& params, const NominalController& controller,
                     Criterion& criterion, const State& x, double u_c, double delta) {
  const Horizon& plan = controller.plan();
  const int first = params.sac.steps_per_period;
  std::vector<double> u1(plan.steps, 0.0);
  if (criterion.params().mig_nominal == MigNominal::kController) {
    u1.assign(controller.schedule().begin(), controller.schedule().end());
  }
  const double u1_0 = u1[0];
  // Keep u1(t0) + δu inside the saturation, where the criterion judges the input as given.
  if (std::abs(u1_0 + delta) > params.model.u_sat_mps2) delta = -delta;
  MigCase c{};
  c.lqr = controller.mode() == ControllerMode::kLqr;
  c.mig = criterion.Evaluate(controller, x, u_c, u1_0 + delta).value;
  const double mig_half = criterion.Evaluate(controller, x, u_c, u1_0 + 0.5 * delta).value;
  const double h = plan.step_s;
  bool kink = false;
  const double j0 = ResimulatedCost(params, x, u1, first, u1_0, h, &kink);
  const double jp = ResimulatedCost(params, x, u1, first, u1_0 + delta, h, &kink);
  const double jm = ResimulatedCost(params, x, u1, first, u1_0 - delta, h, &kink);
  const double jh = ResimulatedCost(params, x, u1, first, u1_0 + 0.5 * delta, h, &kink);
  c.central = 0.5 * (jp - jm);
  c.error_full = std::abs(jp - j0 - c.mig);
  c.error_half = std::abs(jh - j0 - mig_half);
  // Rounding of a sum of ~N·substeps positive terms of size ≤ J.
  c.noise = 1e-13 * std::max({std::abs(j0), std::abs(jp), std::abs(jm)});
  c.kink = kink;
  return c;
}

class MigResimulationTest : public ::testing::TestWithParam<std::tuple<Coupling, MigNominal>> {};

TEST_P(MigResimulationTest, MatchesTheNonlinearResimulationOfTheStateCost) {
  const auto [coupling, nominal] = GetParam();
  const NominalControllerParams params = NominalControllerDefaults(coupling);
  NominalController controller(params);
  CriterionParams criterion_params;
  criterion_params.kind = CriterionKind::kMig;
  criterion_params.mig_nominal = nominal;
  Criterion criterion(criterion_params, params);

  std::mt19937 rng(77);
  std::uniform_real_distribution<double> delta_dist(-0.01 * params.model.u_sat_mps2,
                                                    0.01 * params.model.u_sat_mps2);
  std::normal_distribution<double> kick(0.0, 1.0);
  MigStats smooth;
  MigStats kinked;
  int states = 0, kink_cases = 0, lqr_cases = 0, perturbed = 0;
  // Real closed-loop trajectories from random starts: every 2nd SAC tick, every 30th LQR tick,
  // and a perturbed copy of every 4th sampled state (controller copied, stepped there).
  for (int run = 0; run < 5; ++run) {
    State x = testing::RandomStart(rng);
    controller.Reset();
    for (int k = 0; k < 20 * 60; ++k) {
      NominalController before = controller;
      const double u_c = controller.Step(x);
      const bool lqr = controller.mode() == ControllerMode::kLqr;
      if (k % (lqr ? 30 : 2) == 0) {
        double delta = delta_dist(rng);
        if (delta == 0.0) delta = 0.01;
        const MigCase c = EvaluateCase(params, controller, criterion, x, u_c, delta);
        ++states;
        lqr_cases += c.lqr;
        kink_cases += c.kink;
        (c.kink ? kinked : smooth).Add(c);
        if (states % 4 == 0) {
          State y = x;
          y[kTheta] += 0.3 * kick(rng);
          y[kThetaDot] += 1.0 * kick(rng);
          y[kCartVel] += 0.5 * kick(rng);
          const double u_c_y = before.Step(y);
          const MigCase p = EvaluateCase(params, before, criterion, y, u_c_y, delta_dist(rng));
          ++states;
          ++perturbed;
          lqr_cases += p.lqr;
          kink_cases += p.kink;
          (p.kink ? kinked : smooth).Add(p);
        }
      }
      x = Rk4Step(params.model, x, u_c, params.period_s);
    }
  }
  const std::string report = "states " + std::to_string(states) + " (perturbed " +
                             std::to_string(perturbed) + ", LQR phase " +
                             std::to_string(lqr_cases) + ", horizons crossing ±π " +
                             std::to_string(kink_cases) + ")\n  smooth: " + smooth.Describe() +
                             "\n  crossing ±π (reported apart): " + kinked.Describe();
  std::printf("%s\n", report.c_str());
  RecordProperty("report", report);
  ASSERT_GE(states, 500);
  ASSERT_GE(lqr_cases, 20);
  ASSERT_GE(smooth.significant, 300) << report;
  EXPECT_GE(smooth.sign_agrees, 0.99 * smooth.significant) << report;
  EXPECT_GE(smooth.size_agrees, 0.95 * smooth.significant) << report;
  ASSERT_GE(smooth.convergence_cases, 300) << report;
  EXPECT_GE(smooth.converges, 0.95 * smooth.convergence_cases) << report;
}

INSTANTIATE_TEST_SUITE_P(
    CouplingsAndNominals, MigResimulationTest,
    ::testing::Combine(::testing::Values(Coupling::kPaper, Coupling::kPhysical),
                       ::testing::Values(MigNominal::kZero, MigNominal::kController)));

TEST(Mig, ZeroNominalJudgesTheInputAgainstDoingNothing) {
  const NominalControllerParams params = NominalControllerDefaults();
  NominalController controller(params);
  CriterionParams mig;
  mig.kind = CriterionKind::kMig;
  Criterion criterion(mig, params);
  const State x(2.0, 1.0, 0.0, 0.0);
  const double u_c = controller.Step(x);
  // No input is no change from the zero nominal.
  EXPECT_EQ(criterion.Evaluate(controller, x, u_c, 0.0).value, 0.0);
  EXPECT_TRUE(criterion.Evaluate(controller, x, u_c, 0.0).accepted);
  // Linear in the input; opposite inputs get opposite verdicts unless the value is zero.
  const double plus = criterion.Evaluate(controller, x, u_c, 4.0).value;
  const double minus = criterion.Evaluate(controller, x, u_c, -4.0).value;
  EXPECT_NEAR(plus, -minus, 1e-12 * std::abs(plus));
  EXPECT_NE(criterion.Evaluate(controller, x, u_c, 4.0).accepted,
            criterion.Evaluate(controller, x, u_c, -4.0).accepted);
  // Judged after saturation.
  EXPECT_EQ(criterion.Evaluate(controller, x, u_c, 100.0).value,
            criterion.Evaluate(controller, x, u_c, 20.0).value);
}

TEST(Mig, ControllerNominalAcceptsTheControllersOwnInput) {
  const NominalControllerParams params = NominalControllerDefaults();
  NominalController controller(params);
  CriterionParams mig;
  mig.kind = CriterionKind::kMig;
  mig.mig_nominal = MigNominal::kController;
  Criterion criterion(mig, params);
  for (const State& x : {State(2.0, 1.0, 0.0, 0.0), State(0.05, 0.1, 0.0, 0.0)}) {
    const double u_c = controller.Step(x);
    const CriterionResult result = criterion.Evaluate(controller, x, u_c, u_c);
    EXPECT_EQ(result.value, 0.0);
    EXPECT_TRUE(result.accepted);
  }
}

TEST(Mig, TheWorkspaceIsSizedForTheSacHorizonAndEvaluateMigIsTheCriterionsVerdict) {
  const NominalControllerParams params = NominalControllerDefaults();
  MigWorkspace workspace = MakeMigWorkspace(params);
  const int steps = SacHorizonSteps(params.sac, params.period_s);
  EXPECT_EQ(workspace.zero_plan.steps, steps);
  EXPECT_EQ(workspace.rho.size(), static_cast<std::size_t>(steps + 1));
  // The criterion's verdict is EvaluateMig's, for either nominal, along a swing-up.
  for (const MigNominal nominal : {MigNominal::kZero, MigNominal::kController}) {
    NominalController controller(params);
    Criterion criterion({CriterionKind::kMig, nominal}, params);
    for (const State& x : {State(2.5, -1.0, 0.1, 0.0), State(0.3, 0.5, -0.1, 0.2)}) {
      const double u_c = controller.Step(x);
      for (const double u : {-4.0, 0.5, 3.0}) {
        const CriterionResult direct = EvaluateMig(params, nominal, controller, x, u, workspace);
        const CriterionResult dispatched = criterion.Evaluate(controller, x, u_c, u);
        EXPECT_EQ(direct.value, dispatched.value) << u;
        EXPECT_EQ(direct.accepted, dispatched.accepted) << u;
      }
    }
  }
}

}  // namespace
}  // namespace hsc::core
