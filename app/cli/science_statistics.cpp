#include "hsc/app/cli/science_statistics.hpp"

#include <algorithm>
#include <boost/math/distributions/non_central_t.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace hsc::app::science {
namespace {

double TwoSidedP(double t, double df) {
  if (!std::isfinite(t)) return 0.0;
  const boost::math::students_t dist(df);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(t)));
}

// The noncentrality parameter at which the noncentral t (df) has `probability` below t: the
// cumulative probability falls as the ncp grows, so the root is bracketed by stepping outwards.
double NoncentralityAt(double t, double df, double probability) {
  auto gap = [&](double ncp) {
    return boost::math::cdf(boost::math::non_central_t(df, ncp), t) - probability;
  };
  double step = 2.0;
  double low = t - step;
  while (gap(low) < 0.0) low -= (step *= 2.0);
  step = 2.0;
  double high = t + step;
  while (gap(high) > 0.0) high += (step *= 2.0);
  std::uintmax_t iterations = 200;
  const auto root = boost::math::tools::toms748_solve(
      gap, low, high, boost::math::tools::eps_tolerance<double>(52), iterations);
  return 0.5 * (root.first + root.second);
}

// d = t · scale with its interval from the ncp's: the shared tail of CohensD and CohensDz.
EffectSize FromT(double t, double df, double scale) {
  EffectSize e;
  e.d = t * scale;
  e.ci_low = NoncentralityAt(t, df, 0.975) * scale;
  e.ci_high = NoncentralityAt(t, df, 0.025) * scale;
  e.valid = true;
  return e;
}

double PooledVariance(const Summary& a, const Summary& b) {
  const double na = static_cast<double>(a.n);
  const double nb = static_cast<double>(b.n);
  return ((na - 1.0) * a.sd * a.sd + (nb - 1.0) * b.sd * b.sd) / (na + nb - 2.0);
}

}  // namespace

double Mean(std::span<const double> v) {
  if (v.empty()) return kNaN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

Summary Summarize(std::span<const double> values) {
  Summary s;
  s.n = values.size();
  s.mean = Mean(values);
  if (values.size() < 2) {
    s.sd = kNaN;
    return s;
  }
  double ss = 0.0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(values.size() - 1));
  return s;
}

TTest WelchTTest(std::span<const double> a, std::span<const double> b) {
  TTest test;
  if (a.size() < 2 || b.size() < 2) return test;
  const Summary sa = Summarize(a);
  const Summary sb = Summarize(b);
  const double va = sa.sd * sa.sd / static_cast<double>(sa.n);
  const double vb = sb.sd * sb.sd / static_cast<double>(sb.n);
  if (!(std::sqrt(va + vb) > 1e-12 * std::max(1.0, std::abs(sa.mean - sb.mean)))) return test;
  test.t = (sa.mean - sb.mean) / std::sqrt(va + vb);
  test.df = (va + vb) * (va + vb) /
            (va * va / static_cast<double>(sa.n - 1) + vb * vb / static_cast<double>(sb.n - 1));
  test.p = TwoSidedP(test.t, test.df);
  test.valid = true;
  return test;
}

TTest PairedTTest(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) {
    throw std::invalid_argument("paired t test: " + std::to_string(a.size()) + " and " +
                                std::to_string(b.size()) + " values; expected pairs");
  }
  TTest test;
  if (a.size() < 2) return test;
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  const Summary s = Summarize(d);
  // No variance (up to rounding): the statistic is undefined.
  if (!(s.sd > 1e-12 * std::max(1.0, std::abs(s.mean)))) return test;
  test.t = s.mean / (s.sd / std::sqrt(static_cast<double>(s.n)));
  test.df = static_cast<double>(s.n - 1);
  test.p = TwoSidedP(test.t, test.df);
  test.valid = true;
  return test;
}

TTest StudentTTest(std::span<const double> a, std::span<const double> b) {
  TTest test;
  if (a.size() < 2 || b.size() < 2) return test;
  const Summary sa = Summarize(a);
  const Summary sb = Summarize(b);
  const double se = std::sqrt(PooledVariance(sa, sb) *
                              (1.0 / static_cast<double>(sa.n) + 1.0 / static_cast<double>(sb.n)));
  if (!(se > 1e-12 * std::max(1.0, std::abs(sa.mean - sb.mean)))) return test;
  test.t = (sa.mean - sb.mean) / se;
  test.df = static_cast<double>(sa.n + sb.n - 2);
  test.p = TwoSidedP(test.t, test.df);
  test.valid = true;
  return test;
}

EffectSize CohensD(std::span<const double> a, std::span<const double> b) {
  const TTest t = StudentTTest(a, b);
  if (!t.valid) return {};
  return FromT(
      t.t, t.df,
      std::sqrt(1.0 / static_cast<double>(a.size()) + 1.0 / static_cast<double>(b.size())));
}

EffectSize CohensDz(std::span<const double> a, std::span<const double> b) {
  const TTest t = PairedTTest(a, b);
  if (!t.valid) return {};
  return FromT(t.t, t.df, 1.0 / std::sqrt(static_cast<double>(a.size())));
}

Correlation Pearson(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) {
    throw std::invalid_argument("correlation: " + std::to_string(x.size()) + " and " +
                                std::to_string(y.size()) + " values; expected pairs");
  }
  Correlation c;
  c.n = x.size();
  if (c.n < 3) return c;
  const double mx = Mean(x);
  const double my = Mean(y);
  double sxx = 0.0;
  double syy = 0.0;
  double sxy = 0.0;
  for (std::size_t i = 0; i < c.n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0) || !(syy > 0.0)) return c;
  c.r = std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
  const double df = static_cast<double>(c.n - 2);
  const double denominator = 1.0 - c.r * c.r;
  c.p = denominator > 0.0 ? TwoSidedP(c.r * std::sqrt(df / denominator), df) : 0.0;
  c.ci_low = kNaN;
  c.ci_high = kNaN;
  if (c.n > 3 && denominator > 0.0) {
    const double z = std::atanh(c.r);
    const double half = boost::math::quantile(boost::math::normal(), 0.975) /
                        std::sqrt(static_cast<double>(c.n - 3));
    c.ci_low = std::tanh(z - half);
    c.ci_high = std::tanh(z + half);
  }
  c.valid = true;
  return c;
}

}  // namespace hsc::app::science
