#include "hsc/app/cli/science_anova.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace hsc::app::science {
namespace {

// p of F(1, 2) in closed form: F(1, ν) is t(ν)², and t(2)'s two-sided p is 1 − |t| / √(2 + t²).
double PFOneTwo(double f) {
  return 1.0 - std::sqrt(f) / std::sqrt(2.0 + f);
}

// Two groups of two participants, two blocks: control (1, 3), (3, 5); training (2, 6), (4, 10).
// By hand: grand mean 4.25; SS group 12.5, participants within groups 13, block 24.5,
// group × block 4.5, residual 1 (total 55.5); every df 1 except the errors' 2.
TEST(ScienceAnova, TwoByTwoSumsOfSquaresAndFMatchTheHandComputation) {
  const MixedAnova a = FitMixedAnova({{1, 3}, {3, 5}, {2, 6}, {4, 10}}, {0, 0, 1, 1}, 2);
  ASSERT_TRUE(a.valid) << a.invalid_reason;
  EXPECT_NEAR(a.group.ss, 12.5, 1e-12);
  EXPECT_NEAR(a.group.mse, 13.0 / 2.0, 1e-12);
  EXPECT_NEAR(a.group.f, 12.5 / 6.5, 1e-12);
  EXPECT_EQ(a.group.df1, 1.0);
  EXPECT_EQ(a.group.df2, 2.0);
  EXPECT_NEAR(a.block.ss, 24.5, 1e-12);
  EXPECT_NEAR(a.block.mse, 0.5, 1e-12);
  EXPECT_NEAR(a.block.f, 49.0, 1e-10);
  EXPECT_NEAR(a.interaction.ss, 4.5, 1e-12);
  EXPECT_NEAR(a.interaction.f, 9.0, 1e-10);
  EXPECT_NEAR(a.block.p, PFOneTwo(49.0), 1e-10);
  EXPECT_NEAR(a.interaction.p, PFOneTwo(9.0), 1e-10);
  EXPECT_NEAR(a.group.p, PFOneTwo(12.5 / 6.5), 1e-10);
  EXPECT_NEAR(a.block.partial_eta2, 24.5 / 25.5, 1e-12);
  EXPECT_NEAR(a.block.cohens_f, std::sqrt(24.5 / 1.0), 1e-10);
  EXPECT_NEAR(a.interaction.generalized_eta2, 4.5 / (4.5 + 13.0 + 1.0), 1e-12);
}

// With two blocks there is one contrast: sphericity holds trivially (both ε = 1, nothing for
// Mauchly's test to test) and the corrected p are the uncorrected.
TEST(ScienceAnova, TwoBlocksAreSphericalByConstruction) {
  const MixedAnova a = FitMixedAnova({{1, 3}, {3, 5}, {2, 6}, {4, 10}}, {0, 0, 1, 1}, 2);
  EXPECT_FALSE(a.sphericity.valid);
  EXPECT_NEAR(a.sphericity.gg_epsilon, 1.0, 1e-12);
  EXPECT_NEAR(a.sphericity.hf_epsilon, 1.0, 1e-12);
  EXPECT_NEAR(a.block.p_gg, a.block.p, 1e-12);
  EXPECT_NEAR(a.interaction.p_hf, a.interaction.p, 1e-12);
}

// Participants who differ from their group's block means along one contrast only leave one
// non-zero eigenvalue: the Greenhouse–Geisser ε is at its lower bound 1/(k − 1), and the
// residual matrix is singular, so Mauchly's W is not computable.
TEST(ScienceAnova, ResidualsAlongOneContrastPutGreenhouseGeisserAtItsLowerBound) {
  std::vector<std::vector<double>> y;
  std::vector<int> g;
  const double along[] = {-1.0, 0.5, 1.5, -2.0, 0.25, 0.75};
  const double offset[] = {0.3, -0.2, 0.7, 0.1, -0.4, 0.9};  // constant over blocks
  for (int i = 0; i < 6; ++i) {
    const double base = (i < 3 ? 1.0 : 2.0) + offset[i];
    y.push_back({base + along[i], base - along[i] + 0.5, base + 1.0, base + 2.0});
    g.push_back(i < 3 ? 0 : 1);
  }
  const MixedAnova a = FitMixedAnova(y, g, 2);
  ASSERT_TRUE(a.valid) << a.invalid_reason;
  EXPECT_NEAR(a.sphericity.gg_epsilon, 1.0 / 3.0, 1e-9);
  EXPECT_FALSE(a.sphericity.valid);
}

// The result does not depend on the order of the blocks (the contrasts' basis is arbitrary).
TEST(ScienceAnova, PermutingTheBlocksChangesNothing) {
  const std::vector<std::vector<double>> y = {{1, 2, 4}, {2, 2, 5}, {0, 3, 3}, {3, 1, 6},
                                              {2, 4, 4}, {1, 5, 7}, {4, 3, 9}};
  const std::vector<int> g = {0, 0, 0, 1, 1, 1, 1};
  std::vector<std::vector<double>> permuted;
  for (const auto& row : y) permuted.push_back({row[2], row[0], row[1]});
  const MixedAnova a = FitMixedAnova(y, g, 2);
  const MixedAnova b = FitMixedAnova(permuted, g, 2);
  ASSERT_TRUE(a.sphericity.valid);
  EXPECT_NEAR(a.sphericity.w, b.sphericity.w, 1e-12);
  EXPECT_NEAR(a.sphericity.p, b.sphericity.p, 1e-12);
  EXPECT_NEAR(a.sphericity.gg_epsilon, b.sphericity.gg_epsilon, 1e-12);
  EXPECT_NEAR(a.interaction.f, b.interaction.f, 1e-10);
  EXPECT_GT(a.sphericity.w, 0.0);
  EXPECT_LE(a.sphericity.w, 1.0);
  EXPECT_GE(a.sphericity.gg_epsilon, 0.5 - 1e-12);
  EXPECT_LE(a.sphericity.gg_epsilon, 1.0 + 1e-12);
}

TEST(ScienceAnova, RefusesAnIncompleteDesignAndSaysWhenItCannotBeComputed) {
  EXPECT_THROW(FitMixedAnova({{1, 2}, {3}}, {0, 1}, 2), std::invalid_argument);
  EXPECT_THROW(FitMixedAnova({{1, 2}, {3, 4}}, {0, 2}, 2), std::invalid_argument);
  EXPECT_THROW(FitMixedAnova({{1, 2}}, {0, 1}, 2), std::invalid_argument);
  const MixedAnova one_group = FitMixedAnova({{1, 2}, {3, 5}}, {0, 0}, 2);
  EXPECT_FALSE(one_group.valid);
  EXPECT_EQ(one_group.invalid_reason, "group 2 has no participant");
  const MixedAnova same = FitMixedAnova({{1, 2}, {1, 2}, {3, 4}, {3, 4}}, {0, 0, 1, 1}, 2);
  EXPECT_FALSE(same.valid);
}

}  // namespace
}  // namespace hsc::app::science
