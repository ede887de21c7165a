#include "hsc/core/control/horizon.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "hsc/core/control/lqr.hpp"
#include "resimulation.hpp"

namespace hsc::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kStep = 1.0 / 60.0;
constexpr int kSteps = 90;

class HorizonTest : public ::testing::TestWithParam<Coupling> {
 protected:
  HorizonTest() {
    model_.coupling = GetParam();
    ResizeHorizon(kSteps, kStep, &horizon_);
  }
  CartPendulumParams model_;
  CostParams cost_;
  Horizon horizon_;
};

TEST_P(HorizonTest, SimulationMatchesTheModelsRk4AndTheTrapezoidCost) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  std::uniform_real_distribution<double> input(-20.0, 20.0);
  cost_.p_theta = 5.0;
  for (int trial = 0; trial < 20; ++trial) {
    const State x0(angle(rng), rate(rng), rate(rng), rate(rng));
    for (double& u : horizon_.u) u = input(rng);
    SetHorizonStart(x0, &horizon_);
    ASSERT_TRUE(SimulateHorizon(model_, cost_, cost_.r_control, 0, kInf, &horizon_));
    State x = x0;
    double cost = 0.0;
    for (int k = 0; k < kSteps; ++k) {
      const State next = Rk4Step(model_, x, horizon_.u[k], kStep);
      cost += 0.5 * kStep * (StateCost(cost_, x) + StateCost(cost_, next)) +
              0.5 * kStep * cost_.r_control * horizon_.u[k] * horizon_.u[k];
      x = next;
      const State& node = horizon_.x[k + 1];
      EXPECT_NEAR(WrapAngle(node[kTheta] - x[kTheta]), 0.0, 1e-10) << "step " << k;
      EXPECT_NEAR((node.tail<3>() - x.tail<3>()).norm(), 0.0, 1e-10) << "step " << k;
      EXPECT_NEAR(horizon_.sin_theta[k + 1], std::sin(node[kTheta]), 1e-12);
      EXPECT_NEAR(horizon_.cos_theta[k + 1], std::cos(node[kTheta]), 1e-12);
    }
    cost += TerminalCost(cost_, x);
    EXPECT_NEAR(horizon_.cost, cost, 1e-9 * cost);
  }
}

TEST_P(HorizonTest, SimulationStopsOnceTheCostReachesTheLimit) {
  SetHorizonStart(State(3.0, 0.0, 0.0, 0.0), &horizon_);
  ASSERT_TRUE(SimulateHorizon(model_, cost_, 0.0, 0, kInf, &horizon_));
  const double full = horizon_.cost;
  EXPECT_TRUE(SimulateHorizon(model_, cost_, 0.0, 0, full * 1.0001, &horizon_));
  EXPECT_NEAR(horizon_.cost, full, 1e-12 * full);
  EXPECT_FALSE(SimulateHorizon(model_, cost_, 0.0, 0, 0.5 * full, &horizon_));
  // It stopped at the first node whose accumulated cost reached the limit.
  const auto reached = std::find_if(horizon_.cost_to_node.begin(), horizon_.cost_to_node.end(),
                                    [&](double c) { return c >= 0.5 * full; });
  ASSERT_NE(reached, horizon_.cost_to_node.end());
  EXPECT_LT(reached - horizon_.cost_to_node.begin(), kSteps);
}

TEST_P(HorizonTest, AdjointAtTheStartIsTheGradientOfTheStateCostInTheInitialState) {
  cost_.q_theta_dot = 2.0;
  cost_.p_theta = 30.0;
  cost_.p_cart_vel = 3.0;
  std::vector<State> rho(kSteps + 1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  std::uniform_real_distribution<double> rate(-1.0, 1.0);
  std::uniform_real_distribution<double> input(-5.0, 5.0);
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const State x0(angle(rng), rate(rng), rate(rng), rate(rng));
    for (double& u : horizon_.u) u = input(rng);
    SetHorizonStart(x0, &horizon_);
    SimulateHorizon(model_, cost_, 0.0, 0, kInf, &horizon_);
    ComputeAdjoint(model_, cost_, horizon_, rho);
    constexpr double kDelta = 1e-5;
    bool kink = false;
    State numeric;
    for (int i = 0; i < 4; ++i) {
      State dx = State::Zero();
      dx[i] = kDelta;
      const auto plus = testing::Resimulate(model_, cost_, x0 + dx, horizon_.u, kStep, 10);
      const auto minus = testing::Resimulate(model_, cost_, x0 - dx, horizon_.u, kStep, 10);
      kink = kink || plus.crossed_down || minus.crossed_down;
      numeric[i] = (plus.cost - minus.cost) / (2.0 * kDelta);
    }
    if (kink) continue;
    ++checked;
    EXPECT_LT((rho[0] - numeric).norm(), 1e-4 * numeric.norm())
        << "trial " << trial << " adjoint " << rho[0].transpose() << " numeric "
        << numeric.transpose();
  }
  EXPECT_GE(checked, 10);
}

TEST_P(HorizonTest, InputSensitivityIsTheDerivativeOfTheStateCostInOneStepsInput) {
  std::vector<State> rho(kSteps + 1);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  std::uniform_real_distribution<double> rate(-1.0, 1.0);
  std::uniform_real_distribution<double> input(-5.0, 5.0);
  for (int trial = 0; trial < 10; ++trial) {
    const State x0(angle(rng), rate(rng), rate(rng), rate(rng));
    for (double& u : horizon_.u) u = input(rng);
    SetHorizonStart(x0, &horizon_);
    SimulateHorizon(model_, cost_, 0.0, 0, kInf, &horizon_);
    ComputeAdjoint(model_, cost_, horizon_, rho);
    for (int k : {0, 1, 40}) {
      constexpr double kDelta = 1e-4;
      std::vector<double> plus = horizon_.u;
      std::vector<double> minus = horizon_.u;
      plus[k] += kDelta;
      minus[k] -= kDelta;
      const auto jp = testing::Resimulate(model_, cost_, x0, plus, kStep, 10);
      const auto jm = testing::Resimulate(model_, cost_, x0, minus, kStep, 10);
      if (jp.crossed_down || jm.crossed_down) continue;
      const double numeric = (jp.cost - jm.cost) / (2.0 * kDelta);
      EXPECT_NEAR(InputSensitivityOverStep(model_, cost_, horizon_, rho, k), numeric,
                  1e-4 * std::abs(numeric) + 1e-9)
          << "trial " << trial << " step " << k;
    }
  }
}

TEST_P(HorizonTest, LinearFeedbackRolloutAppliesTheSaturatedGainAtEveryNode) {
  const LqrResult lqr = UprightLqr(model_, LqrParams{});
  const Eigen::Matrix<double, 1, 4> gain = lqr.K.row(0);
  SetHorizonStart(State(0.2, -0.5, 1.0, 0.3), &horizon_);
  SimulateLinearFeedback(model_, cost_, gain, &horizon_);
  for (int k = 0; k < kSteps; ++k) {
    const double expected = std::clamp(-gain.dot(StateError(horizon_.x[k])), -20.0, 20.0);
    EXPECT_DOUBLE_EQ(horizon_.u[k], expected);
  }
  // From near upright, LQR heads back to the goal.
  EXPECT_LT(StateError(horizon_.x[kSteps]).norm(), StateError(horizon_.x[0]).norm());
}

INSTANTIATE_TEST_SUITE_P(BothCouplings, HorizonTest,
                         ::testing::Values(Coupling::kPaper, Coupling::kPhysical));

}  // namespace
}  // namespace hsc::core
