#pragma once

// The mixed-design analysis of variance of `hsc report --science`: one between-participants
// factor (the group) and one within-participants factor (the block), on one value per
// participant and block, with Mauchly's test of sphericity and the Greenhouse–Geisser and
// Huynh–Feldt corrections. The same decomposition as R's
// `aov(y ~ group * block + Error(participant / block))`, and the sphericity statistics of R's
// `mauchly.test` and `anova.mlm(test = "Spherical")` on `lm(cbind(block columns) ~ group)`.
// The F and chi-squared distributions come from Boost.Math, determinants from Eigen.

#include <cstddef>
#include <string>
#include <vector>

namespace hsc::app::science {

/// One effect of the analysis, with its error stratum's mean square (MSE) and effect sizes:
/// partial η² = SS / (SS + SS_error), Cohen's f = √(η²_p / (1 − η²_p)), and the generalised
/// η² of Olejnik & Algina (2003) for a design whose factors are both manipulated:
/// SS / (SS + SS_participants-within-groups + SS_block×participants-within-groups).
struct AnovaEffect {
  double df1 = 0.0;
  double df2 = 0.0;
  double ss = 0.0;
  double mse = 0.0;  ///< the error stratum's mean square, SS_error / df2
  double f = 0.0;
  double p = 1.0;
  double partial_eta2 = 0.0;
  double cohens_f = 0.0;
  double generalized_eta2 = 0.0;
  /// Within-participant effects only: p with both degrees of freedom times the Greenhouse–Geisser
  /// ε, and times min(1, Huynh–Feldt ε) (R's anova.mlm); NaN for the group effect, and where the
  /// Huynh–Feldt ε is not positive (very few participants).
  double p_gg = 0.0;
  double p_hf = 0.0;
};

/// Mauchly's test on the orthonormal contrasts of the blocks, the residual cross-products pooled
/// within groups (n = participants − groups degrees of freedom), with R's p (Anderson's
/// approximation with the second term); the ε of Greenhouse–Geisser and of Huynh–Feldt with
/// Lecoutre's n (R's; the Huynh–Feldt ε is reported as computed, above 1 too). `valid` (W, χ², p)
/// is false with one contrast (two levels: nothing to test, both ε are 1) and when n is smaller
/// than the number of contrasts or the matrix is singular.
struct Sphericity {
  bool valid = false;
  double w = 0.0;
  double chi2 = 0.0;
  double df = 0.0;
  double p = 1.0;
  double gg_epsilon = 1.0;
  double hf_epsilon = 1.0;
};

struct MixedAnova {
  bool valid = false;
  std::string invalid_reason;  ///< why not, when not valid
  std::size_t participants = 0;
  std::size_t groups = 0;
  std::size_t levels = 0;  ///< of the within factor
  AnovaEffect group, block, interaction;
  Sphericity sphericity;
};

/// The analysis of `values[i][j]`, participant i's value at level j of the within factor (every
/// participant must have every level: the design is complete within participants), with
/// `group_of[i]` the participant's group, 0 … groups − 1. Groups may differ in size; the sums of
/// squares are then aov's sequential ones (block before group × block), whose block means weight
/// every participant equally.
/// @throws std::invalid_argument when the rows differ in length or a group index is out of range.
MixedAnova FitMixedAnova(const std::vector<std::vector<double>>& values,
                         const std::vector<int>& group_of, int groups);

}  // namespace hsc::app::science
