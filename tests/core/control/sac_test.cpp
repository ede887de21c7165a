#include "hsc/core/control/sac.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace hsc::core {
namespace {

constexpr double kPeriod = 1.0 / 60.0;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Golden-section search for the minimiser of a convex function on [lo, hi].
template <typename F>
double GoldenMinimiser(F f, double lo, double hi) {
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  for (int i = 0; i < 300 && b - a > 1e-13 * (1.0 + std::abs(a)); ++i) {
    if (f(c) < f(d)) {
      b = d;
    } else {
      a = c;
    }
    c = b - ratio * (b - a);
    d = a + ratio * (b - a);
  }
  return 0.5 * (a + b);
}

TEST(SacOptimalAction, EqualsABruteForceMinimiserOfTheStepFiveObjective) {
  const CartPendulumParams model;
  const CostParams cost;
  const SacParams params;
  const int steps = SacHorizonSteps(params, kPeriod);
  Horizon horizon;
  ResizeHorizon(steps, kPeriod, &horizon);
  std::vector<State> rho(steps + 1);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  std::uniform_real_distribution<double> input(-20.0, 20.0);
  int compared = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const State x(angle(rng), rate(rng), rate(rng), rate(rng));
    for (double& u : horizon.u) u = input(rng);
    SetHorizonStart(x, &horizon);
    SimulateHorizon(model, cost, cost.r_control, 0, kInfinity, &horizon);
    ComputeAdjoint(model, cost, horizon, rho);
    const double alpha_d = params.gamma * horizon.cost;
    for (int k = 0; k < steps; k += 9) {
      const double u1 = horizon.u[k];
      ASSERT_NE(u1, 0.0);
      // ρᵀh with h = D_u f from the model itself.
      StateJacobian a;
      InputJacobian b;
      DynamicsJacobians(model, horizon.x[k], u1, &a, &b);
      const double rho_h = rho[k].dot(b);
      auto objective = [&](double u2) {
        const double mismatch = rho_h * (u2 - u1) - alpha_d;
        return 0.5 * mismatch * mismatch + 0.5 * cost.r_control * u2 * u2;
      };
      const double closed = SacOptimalAction(rho_h, u1, alpha_d, cost.r_control);
      const double bound = 10.0 * (std::abs(closed) + std::abs(u1) + 1.0);
      const double brute = GoldenMinimiser(objective, -bound, bound);
      EXPECT_NEAR(closed, brute, 1e-6 * (1.0 + std::abs(brute)))
          << "trial " << trial << " step " << k;
      // And it is no worse than nearby points.
      EXPECT_LE(objective(closed), objective(closed + 1e-3));
      EXPECT_LE(objective(closed), objective(closed - 1e-3));
      ++compared;
    }
  }
  EXPECT_GE(compared, 300);
}

TEST(SacStep, KeepsAScheduleCheaperThanTheNominalOrTheNominalItself) {
  const CartPendulumParams model;
  const CostParams cost;
  const SacParams params;
  SacWorkspace workspace(params, kPeriod);
  SacStepInfo info;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  int inserted = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const State x(angle(rng), rate(rng), rate(rng), rate(rng));
    SacStep(model, cost, params, x, &workspace, &info);
    const Horizon& kept = workspace.buffers[workspace.kept];
    // Re-simulate the kept schedule from x independently of the step's own bookkeeping.
    Horizon check;
    ResizeHorizon(kept.steps, kept.step_s, &check);
    check.u = kept.u;
    SetHorizonStart(x, &check);
    SimulateHorizon(model, cost, cost.r_control, 0, kInfinity, &check);
    EXPECT_NEAR(check.cost, info.kept_cost, 1e-9 * info.kept_cost);
    if (info.inserted) {
      ++inserted;
      EXPECT_LT(info.kept_cost, info.nominal_cost);
      EXPECT_LE(std::abs(info.action), model.u_sat_mps2);
    } else {
      EXPECT_EQ(info.kept_cost, info.nominal_cost);
    }
    EXPECT_EQ(info.u_c, kept.u[0]);
    for (double u : kept.u) EXPECT_LE(std::abs(u), model.u_sat_mps2);
  }
  EXPECT_GT(inserted, 100);
}

TEST(SacStep, WarmStartIsThePreviousScheduleShiftedByOnePeriod) {
  const CartPendulumParams model;
  const CostParams cost;
  const SacParams params;
  SacWorkspace workspace(params, kPeriod);
  SacStepInfo info;
  State x(std::numbers::pi, 0.0, 0.0, 0.0);
  SacStep(model, cost, params, x, &workspace, &info);
  const std::vector<double> previous = workspace.buffers[workspace.kept].u;
  const int kept_before = workspace.kept;
  x = Rk4Step(model, x, info.u_c, kPeriod);
  SacStep(model, cost, params, x, &workspace, &info);
  // The nominal of this step lives in the buffer kept last time (an insertion goes to the
  // other one).
  const std::vector<double>& nominal = workspace.buffers[kept_before].u;
  for (std::size_t k = 0; k + 1 < previous.size(); ++k) EXPECT_EQ(nominal[k], previous[k + 1]);
  EXPECT_EQ(nominal.back(), 0.0);
}

// The straightforward line search of step 8 (full re-simulations, no early stop, no shared
// prefix), to check that the shortcuts change nothing.
TEST(SacStep, EarlyStoppedLineSearchKeepsWhatTheFullLineSearchKeeps) {
  const CartPendulumParams model;
  const CostParams cost;
  const SacParams params;
  SacWorkspace workspace(params, kPeriod);
  SacStepInfo info;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  Horizon full;
  ResizeHorizon(workspace.buffers[0].steps, kPeriod, &full);
  for (int trial = 0; trial < 100; ++trial) {
    const State x(angle(rng), rate(rng), rate(rng), rate(rng));
    ResetSac(&workspace);
    SacStep(model, cost, params, x, &workspace, &info);
    if (info.application_step < 0) continue;
    // Nominal schedule after a reset is zero.
    std::fill(full.u.begin(), full.u.end(), 0.0);
    SetHorizonStart(x, &full);
    SimulateHorizon(model, cost, cost.r_control, 0, kInfinity, &full);
    const double j1 = full.cost;
    int chosen = 0;
    for (int i = 0; i < params.line_search_steps; ++i) {
      const double lambda = params.lambda0_s * std::pow(params.omega, i);
      const int n = std::max(1, static_cast<int>(std::lround(lambda / kPeriod)));
      const int begin = std::max(0, info.application_step - n / 2);
      const int end = std::min(full.steps, info.application_step - n / 2 + n);
      std::fill(full.u.begin(), full.u.end(), 0.0);
      std::fill(full.u.begin() + begin, full.u.begin() + end, info.action);
      SetHorizonStart(x, &full);
      SimulateHorizon(model, cost, cost.r_control, 0, kInfinity, &full);
      if (full.cost < j1) {
        chosen = end - begin;
        EXPECT_NEAR(full.cost, info.kept_cost, 1e-9 * j1);
        break;
      }
    }
    EXPECT_EQ(info.inserted, chosen > 0) << "trial " << trial;
    EXPECT_EQ(info.duration_steps, chosen) << "trial " << trial;
  }
}

TEST(SacValidate, NamesTheBadField) {
  SacParams params;
  params.omega = 1.5;
  try {
    Validate(params, kPeriod);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("omega"), std::string::npos) << e.what();
  }
  params = SacParams{};
  params.gamma = 2.0;
  EXPECT_THROW(Validate(params, kPeriod), std::invalid_argument);
  EXPECT_EQ(SacHorizonSteps(SacParams{}, kPeriod), 90);
  EXPECT_EQ(SacHorizonSteps(SacDefaultsFor(Coupling::kPhysical), kPeriod), 120);
}

}  // namespace
}  // namespace hsc::core
