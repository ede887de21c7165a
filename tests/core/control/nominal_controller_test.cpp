#include "hsc/core/control/nominal_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

#include "closed_loop.hpp"

namespace hsc::core {
namespace {

constexpr int kTrialTicks = 30 * 60;  // 30 s at 60 Hz.

struct SwingUpOutcome {
  double settled_s;  ///< From this time on the state stays in the success box.
  double max_abs_cart_m;
  double max_abs_input;
};

// Runs a 30-s trial from x0; "settled" is the end of the last tick outside the box.
SwingUpOutcome SwingUp(NominalController& controller, const State& x0) {
  const NominalControllerParams& params = controller.params();
  controller.Reset();
  SwingUpOutcome outcome{0.0, std::abs(x0[kCartPos]), 0.0};
  State x = x0;
  for (int k = 0; k < kTrialTicks; ++k) {
    const bool inside = std::abs(WrapAngle(x[kTheta])) <= 0.15 && std::abs(x[kThetaDot]) <= 0.6;
    if (!inside) outcome.settled_s = (k + 1) * params.period_s;
    const double u = controller.Step(x);
    outcome.max_abs_input = std::max(outcome.max_abs_input, std::abs(u));
    x = Rk4Step(params.model, x, u, params.period_s);
    outcome.max_abs_cart_m = std::max(outcome.max_abs_cart_m, std::abs(x[kCartPos]));
  }
  return outcome;
}

void ExpectSwingsUpAndHolds(const SwingUpOutcome& outcome, const std::string& what) {
  EXPECT_LE(outcome.settled_s, 15.0) << what;
  EXPECT_LE(outcome.max_abs_cart_m, 5.0) << what;
  EXPECT_LE(outcome.max_abs_input, 20.0) << what;
}

// The defaults are ARCHITECTURE §3's numbers (core/README.md, "Defaults"), restated from the
// design text; protocols and the app take them from here.
TEST(NominalControllerDefaults, AreTheDesignsWithTheLqrOnTheRunningCostsWeights) {
  const NominalControllerParams p = NominalControllerDefaults(Coupling::kPaper);
  EXPECT_EQ(p.model, CartPendulumParams{});
  EXPECT_EQ(p.period_s, 1.0 / 60.0);
  EXPECT_EQ(p.sac.horizon_s, 1.5);
  EXPECT_EQ(p.sac.steps_per_period, 1);
  EXPECT_LE(p.sac.gamma, -5.0);  // the method's range: -5 ... -15
  EXPECT_GE(p.sac.gamma, -15.0);
  EXPECT_GE(p.sac.beta, 0.55);  // the method's range: 0.55 ... 1.6
  EXPECT_LE(p.sac.beta, 1.6);
  EXPECT_EQ(p.sac.lambda0_s, 0.5);
  EXPECT_EQ(p.sac.omega, 0.55);
  EXPECT_EQ(p.sac.line_search_steps, 7);  // k = 0 ... 6
  EXPECT_EQ(p.cost, (CostParams{200.0, 0.0, 50.0, 10.0, 0.3, 0.0, 0.0, 0.0, 0.0}));
  EXPECT_EQ(p.lqr, (LqrParams{200.0, 0.0, 50.0, 10.0, 0.3}));
  EXPECT_EQ(p.handover, (HandoverParams{0.15, 0.6, 0.25, 1.0}));
}

TEST(NominalControllerDefaults, ThePhysicalCouplingDiffersOnlyInItsModelAndItsTwoSecondHorizon) {
  NominalControllerParams physical = NominalControllerDefaults(Coupling::kPhysical);
  EXPECT_EQ(physical.model.coupling, Coupling::kPhysical);
  EXPECT_EQ(physical.sac.horizon_s, 2.0);
  physical.model.coupling = Coupling::kPaper;
  physical.sac.horizon_s = 1.5;
  EXPECT_EQ(physical, NominalControllerDefaults(Coupling::kPaper));
}

class SwingUpTest : public ::testing::TestWithParam<Coupling> {};

TEST_P(SwingUpTest, FromRestHangingDownSwingsUpAndStaysInTheBox) {
  NominalController controller(NominalControllerDefaults(GetParam()));
  const SwingUpOutcome outcome = SwingUp(controller, State(std::numbers::pi, 0.0, 0.0, 0.0));
  ExpectSwingsUpAndHolds(outcome, "from rest hanging down");
  RecordProperty("settled_s", std::to_string(outcome.settled_s));
}

INSTANTIATE_TEST_SUITE_P(BothCouplings, SwingUpTest,
                         ::testing::Values(Coupling::kPaper, Coupling::kPhysical));

// 100 seeded random starts per coupling, in four parallel chunks of 25 (the same seed, so the
// chunks together are one sequence of 100 starts).
class RandomStartsTest : public ::testing::TestWithParam<std::tuple<Coupling, int>> {};

TEST_P(RandomStartsTest, EveryStartSwingsUpAndStaysInTheBox) {
  const auto [coupling, chunk] = GetParam();
  NominalController controller(NominalControllerDefaults(coupling));
  std::mt19937 rng(20261214);
  double worst_settle = 0.0;
  double worst_cart = 0.0;
  for (int start = 0; start < 100; ++start) {
    const State x0 = testing::RandomStart(rng);
    if (start / 25 != chunk) continue;
    const SwingUpOutcome outcome = SwingUp(controller, x0);
    ExpectSwingsUpAndHolds(outcome, "start " + std::to_string(start) +
                                        " from θ = " + std::to_string(x0[kTheta]) +
                                        ", θ̇ = " + std::to_string(x0[kThetaDot]) +
                                        ", x_c = " + std::to_string(x0[kCartPos]));
    worst_settle = std::max(worst_settle, outcome.settled_s);
    worst_cart = std::max(worst_cart, outcome.max_abs_cart_m);
  }
  RecordProperty("worst_settled_s", std::to_string(worst_settle));
  RecordProperty("worst_abs_cart_m", std::to_string(worst_cart));
}

INSTANTIATE_TEST_SUITE_P(BothCouplings, RandomStartsTest,
                         ::testing::Combine(::testing::Values(Coupling::kPaper,
                                                              Coupling::kPhysical),
                                            ::testing::Values(0, 1, 2, 3)));

TEST(NominalController, HandsOverToLqrInsideTheBoxAndBackBeyondTheWiderBand) {
  NominalController controller(NominalControllerDefaults());
  controller.Reset();
  controller.Step(State(1.0, 0.0, 0.0, 0.0));
  EXPECT_EQ(controller.mode(), ControllerMode::kSac);
  controller.Step(State(0.1, 0.5, 0.0, 0.0));
  EXPECT_EQ(controller.mode(), ControllerMode::kLqr);
  // Between the bands: stays with LQR.
  controller.Step(State(0.2, 0.8, 0.0, 0.0));
  EXPECT_EQ(controller.mode(), ControllerMode::kLqr);
  controller.Step(State(0.26, 0.0, 0.0, 0.0));
  EXPECT_EQ(controller.mode(), ControllerMode::kSac);
  // Between the bands: stays with SAC.
  controller.Step(State(0.2, 0.0, 0.0, 0.0));
  EXPECT_EQ(controller.mode(), ControllerMode::kSac);
  controller.Reset();
  controller.Step(State(0.1, 1.1, 0.0, 0.0));
  EXPECT_EQ(controller.mode(), ControllerMode::kSac);
}

TEST(NominalController, LqrModeOutputIsTheSaturatedUprightGain) {
  NominalController controller(NominalControllerDefaults());
  const LqrResult lqr = UprightLqr(CartPendulumParams{}, LqrParams{});
  controller.Reset();
  const State x(0.05, -0.2, 0.4, 0.1);
  const double u = controller.Step(x);
  ASSERT_EQ(controller.mode(), ControllerMode::kLqr);
  EXPECT_NEAR(u, std::clamp(-(lqr.K * x)(0, 0), -20.0, 20.0), 1e-12);
  // The plan is the closed-loop rollout: its first input is u_c and its states start at x.
  EXPECT_EQ(controller.schedule()[0], u);
  EXPECT_EQ(controller.plan().x[0], x);
  EXPECT_FALSE(controller.plan().adjoint_valid);
}

TEST(NominalController, IsDeterministicAfterReset) {
  NominalController a(NominalControllerDefaults());
  NominalController b(NominalControllerDefaults());
  const auto run_a = testing::RunClosedLoop(a, State(2.5, 0.3, 0.2, 0.0), 600);
  b.Step(State(0.3, 0.1, 0.0, 0.0));  // history that Reset must clear
  const auto run_b = testing::RunClosedLoop(b, State(2.5, 0.3, 0.2, 0.0), 600);
  ASSERT_EQ(run_a.size(), run_b.size());
  for (std::size_t k = 0; k < run_a.size(); ++k) ASSERT_EQ(run_a[k].u_c, run_b[k].u_c) << k;
}

TEST(NominalController, RejectsBadParametersNamingTheField) {
  NominalControllerParams params = NominalControllerDefaults();
  params.model.length_m = 0.0;
  try {
    NominalController controller(params);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("length_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hsc::core
