#include "hsc/core/metrics/ergodic_metric.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace hsc::core {
namespace {

TEST(ErgodicMetric, UniformSpreadOverTheDomainLeavesOnlyTheGoalsCoefficients) {
  const MetricParams params;
  // Midpoints of a 40 × 40 grid over [−π, π] × [−10, 10]: the time average of every
  // non-constant cosine basis function is exactly zero.
  std::vector<State> states;
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      states.emplace_back(-std::numbers::pi + (i + 0.5) * 2.0 * std::numbers::pi / n,
                          -10.0 + (j + 0.5) * 20.0 / n, 0, 0);
    }
  }
  const int k_max = params.ergodic_basis_per_dim;
  std::vector<double> c(k_max * k_max);
  ErgodicCoefficients(params, states, c);
  for (int k = 1; k < k_max * k_max; ++k) EXPECT_NEAR(c[k], 0.0, 1e-12) << k;
  // ε = Σ_{k≠0} Λ_k φ_k² with φ_k = F_k(0, 0), written out from the definition.
  double expected = 0.0;
  for (int i = 0; i < k_max; ++i) {
    for (int j = 0; j < k_max; ++j) {
      if (i == 0 && j == 0) continue;
      const double h = std::sqrt((i == 0 ? 2.0 : 1.0) * std::numbers::pi) *
                       std::sqrt((j == 0 ? 2.0 : 1.0) * 10.0);
      const double phi =
          std::cos(i * std::numbers::pi / 2.0) * std::cos(j * std::numbers::pi / 2.0) / h;
      expected += std::pow(1.0 + i * i + j * j, -1.5) * phi * phi;
    }
  }
  EXPECT_NEAR(ErgodicMetric(params, states), expected, 1e-12);
  EXPECT_GT(expected, 0.0);
}

TEST(ErgodicMetric, StayingAtTheGoalScoresZero) {
  const std::vector<State> states(100, State::Zero());
  EXPECT_NEAR(ErgodicMetric(MetricParams{}, states), 0.0, 1e-15);
}

TEST(ErgodicMetric, StayingHangingDownMatchesTheClosedForm) {
  // At (π, 0) the basis is cos(k_θ π) cos(k_θ̇ π / 2) / h_k, at the goal cos(k_θ π / 2) cos(k_θ̇ π /
  // 2) / h_k: the difference (−1)^k_θ − cos(k_θ π / 2) is ±1 for odd k_θ, 2 for k_θ ≡ 2 (mod 4), 0
  // for k_θ ≡ 0 (mod 4), and only even k_θ̇ count.
  const std::vector<State> states(50, State(std::numbers::pi, 0.0, 0.0, 0.0));
  const double difference_squared[10] = {0, 1, 4, 1, 0, 1, 4, 1, 0, 1};
  double expected = 0.0;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; j += 2) {
      const double h_squared =
          (i == 0 ? 2.0 : 1.0) * std::numbers::pi * (j == 0 ? 2.0 : 1.0) * 10.0;
      expected += std::pow(1.0 + i * i + j * j, -1.5) * difference_squared[i] / h_squared;
    }
  }
  EXPECT_NEAR(ErgodicMetric(MetricParams{}, states), expected, 1e-14);
  // The same number from an independent evaluation with quadrature norms (core/README.md).
  EXPECT_NEAR(ErgodicMetric(MetricParams{}, states), 0.02469625271, 1e-10);
}

TEST(ErgodicMetric, ScalesInverselyWithTheDomainArea) {
  // Every F_k carries 1/h_k ∝ 1/sqrt(4 L_θ L_θ̇), so for a state at the same place relative to the
  // domain ε ∝ 1 / area: doubling the θ̇ range halves it. This is why ε here is about 1/(40π) of
  // the value on a unit-box domain.
  MetricParams wide;
  wide.ergodic_theta_dot_half_range_radps = 20.0;
  const std::vector<State> states(10, State(std::numbers::pi, 0.0, 0.0, 0.0));
  EXPECT_NEAR(ErgodicMetric(wide, states), ErgodicMetric(MetricParams{}, states) / 2.0, 1e-14);
  std::vector<State> scaled;
  std::vector<State> unscaled;
  for (int i = 0; i < 200; ++i) {
    const double t = 0.05 * i;
    unscaled.emplace_back(2.0 * std::cos(t), 4.0 * std::sin(t), 0.0, 0.0);
    scaled.emplace_back(2.0 * std::cos(t), 8.0 * std::sin(t), 0.0, 0.0);
  }
  EXPECT_NEAR(ErgodicMetric(wide, scaled), ErgodicMetric(MetricParams{}, unscaled) / 2.0, 1e-14);
}

TEST(ErgodicCoefficients, MatchBruteForceEvaluationOfTheDefinition) {
  MetricParams params;
  params.ergodic_basis_per_dim = 7;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(-6.0, 6.0);   // wrapped by the metric
  std::uniform_real_distribution<double> rate(-14.0, 14.0);  // clamped beyond ±10
  std::vector<State> states;
  for (int i = 0; i < 500; ++i) states.emplace_back(angle(rng), rate(rng), 0.0, 0.0);
  std::vector<double> c(49);
  ErgodicCoefficients(params, states, c);
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) {
      // h_k by quadrature of the definition (the midpoint rule is exact for these cosines).
      const int m = 2000;
      double h2 = 0.0;
      for (int a = 0; a < m; ++a) {
        for (int b = 0; b < m; b += 50) {
          const double x = -std::numbers::pi + (a + 0.5) * 2.0 * std::numbers::pi / m;
          const double y = -10.0 + (b + 0.5) * 20.0 / m;
          const double f =
              std::cos(i * std::numbers::pi * (x + std::numbers::pi) / (2.0 * std::numbers::pi)) *
              std::cos(j * std::numbers::pi * (y + 10.0) / 20.0);
          h2 += f * f * (2.0 * std::numbers::pi / m) * (20.0 / m) * 50.0;
        }
      }
      const double h = std::sqrt(h2);
      EXPECT_NEAR(ErgodicBasisNorm(params, i, j), h, 1e-9 * h);
      double sum = 0.0;
      for (const State& s : states) {
        const double theta = std::remainder(s[kTheta], 2.0 * std::numbers::pi);
        const double rate_clamped = std::fmax(-10.0, std::fmin(10.0, s[kThetaDot]));
        sum +=
            std::cos(i * std::numbers::pi * (theta + std::numbers::pi) / (2.0 * std::numbers::pi)) *
            std::cos(j * std::numbers::pi * (rate_clamped + 10.0) / 20.0);
      }
      const double brute = sum / states.size() / ErgodicBasisNorm(params, i, j);
      EXPECT_NEAR(c[i * 7 + j], brute, 1e-12) << i << "," << j;
    }
  }
}

// The accumulator is what ErgodicMetric runs; here it is checked against brute-force evaluation
// of the definition over a trajectory added one state at a time, and across a Reset.
TEST(ErgodicAccumulator, OneStateAtATimeMatchesTheDefinitionAndResets) {
  MetricParams params;
  params.ergodic_basis_per_dim = 5;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> theta(-4.0, 4.0);
  std::uniform_real_distribution<double> theta_dot(-12.0, 12.0);
  std::vector<State> states;
  for (int i = 0; i < 200; ++i) states.emplace_back(theta(rng), theta_dot(rng), 0, 0);
  ErgodicAccumulator accumulator(params);
  for (int i = 0; i < 50; ++i) accumulator.Add(State(1.0, 1.0, 0, 0));
  accumulator.Reset();
  EXPECT_EQ(accumulator.samples(), 0);
  EXPECT_THROW(accumulator.Metric(), std::invalid_argument);
  for (const State& x : states) accumulator.Add(x);
  double expected = 0.0;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      double c = 0.0;
      for (const State& x : states)
        c += ErgodicBasisFunction(params, i, j, x[kTheta], x[kThetaDot]);
      c /= static_cast<double>(states.size());
      const double phi = ErgodicBasisFunction(params, i, j, 0.0, 0.0);
      expected += std::pow(1.0 + i * i + j * j, -1.5) * (c - phi) * (c - phi);
    }
  }
  EXPECT_NEAR(accumulator.Metric(), expected, 1e-12);
  EXPECT_EQ(accumulator.Metric(), ErgodicMetric(params, states));
}

}  // namespace
}  // namespace hsc::core
