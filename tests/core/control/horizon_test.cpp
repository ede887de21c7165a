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

// SimulateCandidates against SimulateHorizon on each candidate alone, as SAC's line search ran
// them one by one: the nominal's prefix up to the candidate's begin, then the candidate's
// schedule with the early stop at the limit. Every node, sin/cos and partial cost must be the
// same bits, and the winner the first candidate that stays below the limit. The starts include
// angles beyond ±π (the wrap's slow path) and rates fast enough for the sin/cos fallback.
TEST_P(HorizonTest, CandidatesInLanesGiveSimulateHorizonsBitsAndItsFirstSuccess) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> angle(-4.0, 4.0);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  std::uniform_real_distribution<double> input(-20.0, 20.0);
  std::uniform_int_distribution<int> node(0, kSteps - 1);
  std::uniform_int_distribution<int> length(1, 30);
  Horizon alone;
  ResizeHorizon(kSteps, kStep, &alone);
  std::vector<Horizon> lanes(kCandidateLanes);
  std::vector<Horizon*> out;
  for (Horizon& lane : lanes) {
    ResizeHorizon(kSteps, kStep, &lane);
    out.push_back(&lane);
  }
  int winners = 0;
  int losers = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double fast = trial % 10 == 0 ? 45.0 : 1.0;
    SetHorizonStart(State(angle(rng), fast * rate(rng), rate(rng), rate(rng)), &horizon_);
    for (double& u : horizon_.u) u = trial % 3 == 0 ? 0.0 : input(rng);
    SimulateHorizon(model_, cost_, cost_.r_control, 0, kInf, &horizon_);
    std::vector<CandidateSchedule> candidates(1 + trial % kCandidateLanes);
    const int tau = node(rng);
    const double action = input(rng);
    for (CandidateSchedule& candidate : candidates) {
      const int duration = length(rng);
      candidate.begin = std::max(0, tau - duration / 2);
      candidate.end = std::min(kSteps, tau - duration / 2 + duration);
      candidate.action = action;
    }
    // A limit some candidates reach and some do not.
    const double limit = horizon_.cost * (trial % 2 == 0 ? 1.0 : 0.9);
    int expected = -1;
    std::vector<double> expected_cost_to_node;
    std::vector<State> expected_x;
    double expected_cost = 0.0;
    for (std::size_t j = 0; j < candidates.size() && expected < 0; ++j) {
      alone.u = horizon_.u;
      std::fill(alone.u.begin() + candidates[j].begin, alone.u.begin() + candidates[j].end, action);
      std::copy(horizon_.x.begin(), horizon_.x.end(), alone.x.begin());
      alone.sin_theta = horizon_.sin_theta;
      alone.cos_theta = horizon_.cos_theta;
      alone.cost_to_node = horizon_.cost_to_node;
      if (SimulateHorizon(model_, cost_, cost_.r_control, candidates[j].begin, limit, &alone)) {
        expected = static_cast<int>(j);
        expected_x = alone.x;
        expected_cost_to_node = alone.cost_to_node;
        expected_cost = alone.cost;
      }
    }
    const int winner =
        SimulateCandidates(model_, cost_, cost_.r_control, horizon_, candidates, limit, out);
    ASSERT_EQ(winner, expected) << "trial " << trial;
    if (winner < 0) {
      ++losers;
      continue;
    }
    ++winners;
    const Horizon& kept = lanes[winner];
    EXPECT_EQ(kept.cost, expected_cost) << "trial " << trial;
    EXPECT_EQ(kept.u, alone.u) << "trial " << trial;
    EXPECT_EQ(kept.cost_to_node, expected_cost_to_node) << "trial " << trial;
    EXPECT_EQ(kept.sin_theta, alone.sin_theta) << "trial " << trial;
    EXPECT_EQ(kept.cos_theta, alone.cos_theta) << "trial " << trial;
    for (int k = 0; k <= kSteps; ++k) {
      ASSERT_EQ(kept.x[k], expected_x[k]) << "trial " << trial << " node " << k;
    }
  }
  EXPECT_GT(winners, 30);
  EXPECT_GT(losers, 30);
}

// SimulateHorizons and ComputeAdjoints in lanes against SimulateHorizon and ComputeAdjoint one
// horizon at a time: the same bits for one to kCandidateLanes horizons, from starts beyond ±π and
// fast enough for the sin/cos fallback, under random schedules.
TEST_P(HorizonTest, HorizonsAndAdjointsInLanesGiveTheBitsOfOneAtATime) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> angle(-4.0, 4.0);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  std::uniform_real_distribution<double> input(-20.0, 20.0);
  std::vector<Horizon> lanes(kCandidateLanes);
  std::vector<std::vector<State>> rho(kCandidateLanes, std::vector<State>(kSteps + 1));
  for (Horizon& lane : lanes) ResizeHorizon(kSteps, kStep, &lane);
  for (int trial = 0; trial < 40; ++trial) {
    const int count = 1 + trial % kCandidateLanes;
    std::vector<Horizon*> out;
    std::vector<const Horizon*> read;
    std::vector<std::span<State>> rho_out;
    std::vector<double> r;
    for (int j = 0; j < count; ++j) {
      const double fast = (trial + j) % 5 == 0 ? 45.0 : 1.0;
      SetHorizonStart(State(angle(rng), fast * rate(rng), rate(rng), rate(rng)), &lanes[j]);
      for (double& u : lanes[j].u) u = j == 1 ? 0.0 : input(rng);
      out.push_back(&lanes[j]);
      read.push_back(&lanes[j]);
      rho_out.push_back(rho[j]);
      r.push_back(j == 1 ? 0.0 : cost_.r_control);
    }
    SimulateHorizons(model_, cost_, r, out);
    ComputeAdjoints(model_, cost_, read, rho_out);
    for (int j = 0; j < count; ++j) {
      horizon_.u = lanes[j].u;
      SetHorizonStart(lanes[j].x[0], &horizon_);
      SimulateHorizon(model_, cost_, r[j], 0, kInf, &horizon_);
      std::vector<State> expected_rho(kSteps + 1);
      ComputeAdjoint(model_, cost_, horizon_, expected_rho);
      EXPECT_EQ(lanes[j].cost, horizon_.cost) << "trial " << trial << " lane " << j;
      EXPECT_EQ(lanes[j].cost_to_node, horizon_.cost_to_node) << "trial " << trial;
      EXPECT_EQ(lanes[j].sin_theta, horizon_.sin_theta) << "trial " << trial;
      EXPECT_EQ(lanes[j].cos_theta, horizon_.cos_theta) << "trial " << trial;
      for (int k = 0; k <= kSteps; ++k) {
        ASSERT_EQ(lanes[j].x[k], horizon_.x[k]) << "trial " << trial << " node " << k;
        ASSERT_EQ(rho[j][k], expected_rho[k]) << "trial " << trial << " node " << k;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothCouplings, HorizonTest,
                         ::testing::Values(Coupling::kPaper, Coupling::kPhysical));

}  // namespace
}  // namespace hsc::core
