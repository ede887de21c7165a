#include "hsc/core/model/cart_pendulum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace hsc::core {
namespace {

constexpr double kPi = std::numbers::pi;

CartPendulumParams ParamsWith(Coupling coupling) {
  CartPendulumParams params;
  params.coupling = coupling;
  return params;
}

// The defaults are ARCHITECTURE §3's numbers (core/README.md, "Defaults"), restated from the
// design text; protocols and the app take them from here.
TEST(CartPendulumParams, DefaultsAreTheLabsCartPendulum) {
  const CartPendulumParams p;
  EXPECT_EQ(p.gravity_mps2, 9.81);
  EXPECT_EQ(p.length_m, 2.0);
  EXPECT_EQ(p.mass_kg, 0.1);
  EXPECT_EQ(p.damping, 0.1);
  EXPECT_EQ(p.coupling, Coupling::kPaper);
  EXPECT_EQ(p.u_sat_mps2, 20.0);
}

TEST(CartPendulumParams, EqualityComparesEveryField) {
  const CartPendulumParams a;
  CartPendulumParams b;
  EXPECT_EQ(a, b);
  b.coupling = Coupling::kPhysical;
  EXPECT_NE(a, b);
  b = a;
  b.damping = 0.2;
  EXPECT_NE(a, b);
  b = a;
  b.u_sat_mps2 = 15.0;
  EXPECT_NE(a, b);
}

TEST(WrapAngle, MapsIntoHalfOpenIntervalMinusPiToPi) {
  EXPECT_DOUBLE_EQ(WrapAngle(0.3), 0.3);
  EXPECT_DOUBLE_EQ(WrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(WrapAngle(3.0 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(2.0 * kPi + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(WrapAngle(-2.0 * kPi - 0.25), -0.25, 1e-12);
  EXPECT_NEAR(WrapAngle(7.5), 7.5 - 2.0 * kPi, 1e-12);
}

TEST(Dynamics, MatchesPaperEquationFourTermByTerm) {
  const CartPendulumParams params = ParamsWith(Coupling::kPaper);
  const State x(0.4, -1.2, 0.7, 2.0);
  const double u = 3.0;
  const State f = Dynamics(params, x, u);
  EXPECT_DOUBLE_EQ(f[kTheta], -1.2);
  EXPECT_NEAR(f[kThetaDot], 9.81 / 2.0 * std::sin(0.4) + 3.0 * std::cos(0.4) + 0.1 / 0.4 * 1.2,
              1e-12);
  EXPECT_DOUBLE_EQ(f[kCartPos], 2.0);
  EXPECT_DOUBLE_EQ(f[kCartVel], 3.0);
}

TEST(Dynamics, PhysicalCouplingIsMinusCosOverLength) {
  const CartPendulumParams params = ParamsWith(Coupling::kPhysical);
  const State x(0.4, 0.0, 0.0, 0.0);
  const double u = 3.0;
  EXPECT_NEAR(Dynamics(params, x, u)[kThetaDot],
              9.81 / 2.0 * std::sin(0.4) - 3.0 * std::cos(0.4) / 2.0, 1e-12);
}

TEST(Dynamics, RightwardAccelerationTipsUprightPendulumLeftInThePicture) {
  for (Coupling coupling : {Coupling::kPaper, Coupling::kPhysical}) {
    const CartPendulumParams params = ParamsWith(coupling);
    // One short step from upright at rest with a rightward push; the bob's offset from the
    // cart, as drawn, must become negative (left).
    const State next = Rk4Step(params, State::Zero(), 5.0, 0.05);
    EXPECT_LT(BobOffsetX(params, next[kTheta]), 0.0);
  }
}

class JacobianTest : public ::testing::TestWithParam<Coupling> {};

TEST_P(JacobianTest, AnalyticJacobiansMatchCentralDifferencesAtRandomStates) {
  const CartPendulumParams params = ParamsWith(GetParam());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> rate(-8.0, 8.0);
  std::uniform_real_distribution<double> input(-20.0, 20.0);
  constexpr double kStep = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const State x(angle(rng), rate(rng), rate(rng), rate(rng));
    const double u = input(rng);
    StateJacobian a;
    InputJacobian b;
    DynamicsJacobians(params, x, u, &a, &b);
    for (int j = 0; j < 4; ++j) {
      State dx = State::Zero();
      dx[j] = kStep;
      const State column =
          (Dynamics(params, x + dx, u) - Dynamics(params, x - dx, u)) / (2.0 * kStep);
      EXPECT_LT((a.col(j) - column).norm(), 1e-6) << "column " << j << " at trial " << trial;
    }
    const State du =
        (Dynamics(params, x, u + kStep) - Dynamics(params, x, u - kStep)) / (2.0 * kStep);
    EXPECT_LT((b - du).norm(), 1e-6) << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(BothCouplings, JacobianTest,
                         ::testing::Values(Coupling::kPaper, Coupling::kPhysical));

TEST(Rk4Step, ConvergesAtFourthOrderOnTheFreePendulum) {
  const CartPendulumParams params;
  const State x0(2.0, 0.5, 0.0, 0.3);
  auto simulate = [&](int steps) {
    State x = x0;
    for (int i = 0; i < steps; ++i) x = Rk4Step(params, x, 1.5, 1.0 / steps);
    return x;
  };
  const State reference = simulate(4096);
  const double coarse = (simulate(32) - reference).norm();
  const double fine = (simulate(64) - reference).norm();
  // Halving the step shrinks the error by about 2⁴ = 16.
  EXPECT_GT(coarse / fine, 12.0);
  EXPECT_LT(coarse / fine, 20.0);
}

TEST(Rk4Step, CartIntegratesConstantAccelerationExactly) {
  const CartPendulumParams params;
  State x(kPi, 0.0, 0.5, 1.0);
  for (int i = 0; i < 60; ++i) x = Rk4Step(params, x, 2.0, 1.0 / 60.0);
  EXPECT_NEAR(x[kCartPos], 0.5 + 1.0 + 0.5 * 2.0, 1e-12);
  EXPECT_NEAR(x[kCartVel], 1.0 + 2.0, 1e-12);
}

}  // namespace
}  // namespace hsc::core
