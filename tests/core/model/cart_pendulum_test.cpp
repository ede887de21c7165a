#include "hsc/core/model/cart_pendulum.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace hsc::core {
namespace {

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
  EXPECT_DOUBLE_EQ(WrapAngle(std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(WrapAngle(-std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(WrapAngle(3.0 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(2.0 * std::numbers::pi + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(WrapAngle(-2.0 * std::numbers::pi - 0.25), -0.25, 1e-12);
  EXPECT_NEAR(WrapAngle(7.5), 7.5 - 2.0 * std::numbers::pi, 1e-12);
}

// The definition: fmod(θ + π, 2π) moved into (0, 2π], minus π.
double WrapAngleByFmod(double angle_rad) {
  if (angle_rad > -std::numbers::pi && angle_rad <= std::numbers::pi) return angle_rad;
  double wrapped = std::fmod(angle_rad + std::numbers::pi, 2.0 * std::numbers::pi);
  if (wrapped <= 0.0) wrapped += 2.0 * std::numbers::pi;
  return wrapped - std::numbers::pi;
}

TEST(WrapAngle, GivesTheFmodDefinitionsBitsWithinAndBeyondTwoTurns) {
  std::vector<double> angles;
  for (int turns = -6; turns <= 6; ++turns) {
    for (const double base : {-std::numbers::pi, std::numbers::pi, 0.0, 0.5 * std::numbers::pi}) {
      const double edge = base + turns * 2.0 * std::numbers::pi;
      double below = edge;
      double above = edge;
      for (int ulp = 0; ulp < 4; ++ulp) {
        angles.push_back(below);
        angles.push_back(above);
        below = std::nextafter(below, -1e9);
        above = std::nextafter(above, 1e9);
      }
    }
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> any(-40.0, 40.0);
  for (int i = 0; i < 200000; ++i) angles.push_back(any(rng));
  for (const double a : angles) {
    const double wrapped = WrapAngle(a);
    const double expected = WrapAngleByFmod(a);
    EXPECT_EQ(std::signbit(wrapped), std::signbit(expected)) << a;
    ASSERT_EQ(wrapped, expected) << std::hexfloat << a;
  }
  EXPECT_TRUE(std::isnan(WrapAngle(std::nan(""))));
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
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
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

// The classical scheme on f in long double (sinl/cosl at every stage): the truth Rk4Step's
// double arithmetic, its stages' sines and cosines by angle addition included, rounds.
State ClassicalRk4InLongDouble(const CartPendulumParams& p, const State& x, double u, double dt) {
  using R = long double;
  const R l = p.length_m;
  const R g_over_l = static_cast<R>(p.gravity_mps2) / l;
  const R viscous = static_cast<R>(p.damping) / (static_cast<R>(p.mass_kg) * l * l);
  const auto f = [&](const R(&y)[4], R(&out)[4]) {
    const R c = std::cos(y[0]);
    const R coupling = p.coupling == Coupling::kPaper ? u * c : -u * c / l;
    out[0] = y[1];
    out[1] = g_over_l * std::sin(y[0]) + coupling - viscous * y[1];
    out[2] = y[3];
    out[3] = u;
  };
  const R h = dt;
  R y0[4] = {x[0], x[1], x[2], x[3]};
  R k1[4], k2[4], k3[4], k4[4], y[4];
  f(y0, k1);
  for (int i = 0; i < 4; ++i) y[i] = y0[i] + h / 2 * k1[i];
  f(y, k2);
  for (int i = 0; i < 4; ++i) y[i] = y0[i] + h / 2 * k2[i];
  f(y, k3);
  for (int i = 0; i < 4; ++i) y[i] = y0[i] + h * k3[i];
  f(y, k4);
  State next;
  for (int i = 0; i < 4; ++i) {
    next[i] = static_cast<double>(y0[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]));
  }
  next[kTheta] = WrapAngle(next[kTheta]);
  return next;
}

TEST(Rk4Step, IsTheClassicalSchemeOnDynamicsToRounding) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> any(-4.0, 4.0);
  for (const Coupling coupling : {Coupling::kPaper, Coupling::kPhysical}) {
    const CartPendulumParams params = ParamsWith(coupling);
    for (const double dt : {1e-3, 1.0 / 60.0, 0.05}) {
      for (int i = 0; i < 2000; ++i) {
        const State x(any(rng), any(rng), any(rng), any(rng));
        const double u = 5.0 * any(rng);
        const State truth = ClassicalRk4InLongDouble(params, x, u, dt);
        const State next = Rk4Step(params, x, u, dt);
        // A few units in the last place of the state's own size (θ across ±π compared wrapped).
        ASSERT_NEAR(WrapAngle(next[kTheta] - truth[kTheta]), 0.0, 4e-15 * 4.0) << i;
        for (int c = 1; c < 4; ++c) {
          ASSERT_NEAR(next[c], truth[c], 4e-15 * std::max(1.0, std::abs(truth[c])))
              << i << " component " << c << " dt " << dt;
        }
      }
    }
  }
}

TEST(Rk4Step, CartIntegratesConstantAccelerationExactly) {
  const CartPendulumParams params;
  State x(std::numbers::pi, 0.0, 0.5, 1.0);
  for (int i = 0; i < 60; ++i) x = Rk4Step(params, x, 2.0, 1.0 / 60.0);
  EXPECT_NEAR(x[kCartPos], 0.5 + 1.0 + 0.5 * 2.0, 1e-12);
  EXPECT_NEAR(x[kCartVel], 1.0 + 2.0, 1e-12);
}

}  // namespace
}  // namespace hsc::core
