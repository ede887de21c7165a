#include "hsc/core/control/cost.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace hsc::core {
namespace {

TEST(StateCost, IsHalfTheWeightedSquaredErrorWithTheDesignDefaults) {
  const CostParams params;
  const State x(0.5, 2.0, -1.0, 0.25);
  const double expected = 0.5 * (200.0 * 0.25 + 0.0 * 4.0 + 50.0 * 1.0 + 10.0 * 0.0625);
  EXPECT_NEAR(StateCost(params, x), expected, 1e-12);
  EXPECT_DOUBLE_EQ(params.r_control, 0.3);
  EXPECT_DOUBLE_EQ(TerminalCost(params, x), 0.0);
}

TEST(StateCost, WrapsTheAngleSoFullTurnsCostNothing) {
  const CostParams params;
  const State x(0.3, 0.1, 0.2, 0.0);
  State turned = x;
  turned[kTheta] += 4.0 * std::numbers::pi;
  EXPECT_NEAR(StateCost(params, turned), StateCost(params, x), 1e-9);
  EXPECT_NEAR(StateCostGradient(params, turned)[kTheta], 200.0 * 0.3, 1e-9);
  // Hanging down is the most expensive angle, approached from either side.
  EXPECT_NEAR(StateCost(params, State(std::numbers::pi - 1e-9, 0, 0, 0)),
              StateCost(params, State(-std::numbers::pi + 1e-9, 0, 0, 0)), 1e-6);
}

TEST(StateCostGradient, MatchesCentralDifferencesAwayFromTheKink) {
  CostParams params;
  params.q_theta_dot = 3.0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  std::uniform_real_distribution<double> other(-5.0, 5.0);
  constexpr double kStep = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const State x(angle(rng), other(rng), other(rng), other(rng));
    const State gradient = StateCostGradient(params, x);
    for (int i = 0; i < 4; ++i) {
      State dx = State::Zero();
      dx[i] = kStep;
      const double numeric =
          (StateCost(params, x + dx) - StateCost(params, x - dx)) / (2.0 * kStep);
      EXPECT_NEAR(gradient[i], numeric, 1e-5 * (1.0 + std::abs(numeric)));
    }
  }
}

TEST(StateCostGradient, JumpsSignAcrossHangingDown) {
  const CostParams params;
  EXPECT_GT(StateCostGradient(params, State(std::numbers::pi - 0.01, 0, 0, 0))[kTheta], 600.0);
  EXPECT_LT(StateCostGradient(params, State(-std::numbers::pi + 0.01, 0, 0, 0))[kTheta], -600.0);
}

TEST(TerminalCost, UsesTheTerminalWeights) {
  CostParams params;
  params.p_theta = 4.0;
  params.p_cart_vel = 2.0;
  const State x(0.5, 1.0, 1.0, 3.0);
  EXPECT_NEAR(TerminalCost(params, x), 0.5 * (4.0 * 0.25 + 2.0 * 9.0), 1e-12);
  EXPECT_NEAR(TerminalCostGradient(params, x)[kCartVel], 6.0, 1e-12);
}

TEST(SacRunningCost, AddsHalfRTimesTheSquaredInput) {
  const CostParams params;
  const State x(0.1, 0.0, 0.0, 0.0);
  EXPECT_NEAR(SacRunningCost(params, x, 2.0), StateCost(params, x) + 0.5 * 0.3 * 4.0, 1e-12);
}

TEST(CostValidate, NamesTheBadField) {
  CostParams params;
  params.q_cart_pos = -1.0;
  try {
    Validate(params);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q_cart_pos"), std::string::npos) << e.what();
  }
  params = CostParams{};
  params.r_control = 0.0;
  EXPECT_THROW(Validate(params), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::core
