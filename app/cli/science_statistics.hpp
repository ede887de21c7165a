#pragma once

// The statistics of `hsc report --science`: summaries, Welch's, Student's and the paired t test,
// Pearson's correlation, standardised mean differences with their confidence intervals, as plain
// functions over plain data so they can be checked against hand-computed truth and R. The
// distributions (Student's t, noncentral t, normal) come from Boost.Math.

#include <cstddef>
#include <limits>
#include <span>

namespace hsc::app::science {

/// What a statistic is when it is undefined (too few values, a zero variance).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The arithmetic mean; NaN when there are no values.
double Mean(std::span<const double> v);

struct Summary {
  std::size_t n = 0;
  double mean = 0.0;  ///< NaN when n = 0
  double sd = 0.0;    ///< sample SD (n − 1); NaN when n < 2
};
Summary Summarize(std::span<const double> values);

/// A t test; `valid` is false when it cannot be computed (too few values, zero variance).
struct TTest {
  bool valid = false;
  double t = 0.0;
  double df = 0.0;
  double p = 1.0;  ///< two-sided
};
/// Welch's two-sample t test of mean(a) − mean(b) (R's t.test default, as the paper's
/// fractional degrees of freedom show).
TTest WelchTTest(std::span<const double> a, std::span<const double> b);
/// Paired t test of mean(a − b); a and b must have the same length.
TTest PairedTTest(std::span<const double> a, std::span<const double> b);
/// Student's two-sample t test of mean(a) − mean(b) with the pooled variance, n_a + n_b − 2
/// degrees of freedom (R's t.test(var.equal = TRUE), the paper's retention test).
TTest StudentTTest(std::span<const double> a, std::span<const double> b);

/// A standardised mean difference with its 95 % confidence interval; `valid` is false when it
/// cannot be computed (too few values, zero variance).
struct EffectSize {
  bool valid = false;
  double d = 0.0;
  double ci_low = 0.0;
  double ci_high = 0.0;
};
/// Cohen's d of mean(a) − mean(b) over the pooled SD, with the exact 95 % interval of its
/// noncentrality: the ncp at which Student's t (n_a + n_b − 2 df) puts the observed t at the
/// 97.5th and 2.5th percentile, times √(1/n_a + 1/n_b) (Steiger & Fouladi's inversion).
EffectSize CohensD(std::span<const double> a, std::span<const double> b);
/// Cohen's d_z of the paired differences a − b (their mean over their SD), with the same
/// noncentral-t interval (n − 1 df) divided by √n.
EffectSize CohensDz(std::span<const double> a, std::span<const double> b);

/// Pearson's product-moment correlation with its two-sided test (t = r √((n−2)/(1−r²)), n − 2
/// degrees of freedom, R's cor.test).
/// The 95 % interval is Fisher's z ± 1.96/√(n − 3), as cor.test's (NaN when n < 4).
struct Correlation {
  bool valid = false;
  std::size_t n = 0;
  double r = 0.0;
  double p = 1.0;
  double ci_low = 0.0;
  double ci_high = 0.0;
};
Correlation Pearson(std::span<const double> x, std::span<const double> y);

}  // namespace hsc::app::science
