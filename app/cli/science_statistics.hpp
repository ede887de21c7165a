#pragma once

// The statistics of `hsc report --science`: summaries, Welch's and the paired t test, Pearson's
// correlation, as plain functions over plain data so they can be checked against hand-computed
// truth. Student's t distribution comes from Boost.Math.

#include <cstddef>
#include <span>

namespace hsc::app::science {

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

/// Pearson's product-moment correlation with its two-sided test (t = r √((n−2)/(1−r²)), n − 2
/// degrees of freedom, R's cor.test).
struct Correlation {
  bool valid = false;
  std::size_t n = 0;
  double r = 0.0;
  double p = 1.0;
};
Correlation Pearson(std::span<const double> x, std::span<const double> y);

}  // namespace hsc::app::science
