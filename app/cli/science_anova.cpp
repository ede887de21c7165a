#include "hsc/app/cli/science_anova.hpp"

#include <Eigen/Dense>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <stdexcept>

#include "hsc/app/cli/science_statistics.hpp"

namespace hsc::app::science {
namespace {

// NaN where the degrees of freedom are not positive (a Huynh–Feldt ε below zero, which its
// formula gives for very few participants).
double UpperF(double f, double df1, double df2) {
  if (!std::isfinite(f) || !(df1 > 0.0) || !(df2 > 0.0)) return kNaN;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f(df1, df2), f));
}

double UpperChi2(double x, double df) {
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(df), x));
}

// F, p and the effect sizes of an effect from its sums of squares.
AnovaEffect Effect(double ss, double df1, double ss_error, double df2, double ss_all_errors) {
  AnovaEffect e;
  e.df1 = df1;
  e.df2 = df2;
  e.ss = ss;
  e.mse = ss_error / df2;
  e.f = (ss / df1) / e.mse;
  e.p = UpperF(e.f, df1, df2);
  e.partial_eta2 = ss / (ss + ss_error);
  e.cohens_f = std::sqrt(e.partial_eta2 / (1.0 - e.partial_eta2));
  e.generalized_eta2 = ss / (ss + ss_all_errors);
  e.p_gg = kNaN;
  e.p_hf = kNaN;
  return e;
}

// Orthonormal contrasts of k levels (k − 1 rows, each orthogonal to the constant): normalised
// Helmert contrasts. Mauchly's W and both ε are invariant to the choice of basis.
Eigen::MatrixXd Contrasts(std::size_t k) {
  const auto n = static_cast<Eigen::Index>(k);
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(n - 1, n);
  for (Eigen::Index r = 0; r + 1 < n; ++r) {
    const double m = static_cast<double>(r + 1);
    for (Eigen::Index c = 0; c <= r; ++c) t(r, c) = 1.0;
    t(r, r + 1) = -m;
    t.row(r) /= std::sqrt(m * (m + 1.0));
  }
  return t;
}

}  // namespace

MixedAnova FitMixedAnova(const std::vector<std::vector<double>>& values,
                         const std::vector<int>& group_of, int groups) {
  if (values.size() != group_of.size()) {
    throw std::invalid_argument("mixed ANOVA: " + std::to_string(values.size()) +
                                " participants and " + std::to_string(group_of.size()) +
                                " group labels; expected one label per participant");
  }
  MixedAnova a;
  a.participants = values.size();
  a.groups = static_cast<std::size_t>(groups);
  a.levels = values.empty() ? 0 : values.front().size();
  const std::size_t n_total = a.participants;
  const std::size_t k = a.levels;
  std::vector<std::size_t> size_of(a.groups, 0);
  for (std::size_t i = 0; i < n_total; ++i) {
    if (values[i].size() != k) {
      throw std::invalid_argument("mixed ANOVA: participant " + std::to_string(i) + " has " +
                                  std::to_string(values[i].size()) + " levels; expected " +
                                  std::to_string(k) + " (a complete design)");
    }
    if (group_of[i] < 0 || group_of[i] >= groups) {
      throw std::invalid_argument("mixed ANOVA: group " + std::to_string(group_of[i]) +
                                  "; expected 0 to " + std::to_string(groups - 1));
    }
    ++size_of[static_cast<std::size_t>(group_of[i])];
  }
  for (std::size_t h = 0; h < a.groups; ++h) {
    if (size_of[h] == 0) {
      a.invalid_reason = "group " + std::to_string(h + 1) + " has no participant";
      return a;
    }
  }
  if (k < 2 || n_total <= a.groups) {
    a.invalid_reason = "needs two or more levels and more participants than groups";
    return a;
  }

  // Means: grand, per participant, per group, per level, per group and level.
  const double nk = static_cast<double>(n_total * k);
  double grand = 0.0;
  std::vector<double> person(n_total, 0.0);
  std::vector<double> group(a.groups, 0.0);
  std::vector<double> level(k, 0.0);
  std::vector<std::vector<double>> cell(a.groups, std::vector<double>(k, 0.0));
  for (std::size_t i = 0; i < n_total; ++i) {
    const auto h = static_cast<std::size_t>(group_of[i]);
    for (std::size_t j = 0; j < k; ++j) {
      const double y = values[i][j];
      grand += y / nk;
      person[i] += y / static_cast<double>(k);
      level[j] += y / static_cast<double>(n_total);
      cell[h][j] += y / static_cast<double>(size_of[h]);
    }
  }
  for (std::size_t h = 0; h < a.groups; ++h) {
    for (std::size_t j = 0; j < k; ++j) group[h] += cell[h][j] / static_cast<double>(k);
  }

  // The between-participants stratum: group and participants within groups.
  double ss_group = 0.0;
  for (std::size_t h = 0; h < a.groups; ++h) {
    ss_group += static_cast<double>(size_of[h] * k) * (group[h] - grand) * (group[h] - grand);
  }
  double ss_persons = 0.0;
  for (std::size_t i = 0; i < n_total; ++i) {
    const double d = person[i] - group[static_cast<std::size_t>(group_of[i])];
    ss_persons += static_cast<double>(k) * d * d;
  }
  // The within stratum: block, group × block and the residual (block × participants within
  // groups), from the deviations of each value from its participant's mean.
  double ss_block = 0.0;
  for (std::size_t j = 0; j < k; ++j) {
    ss_block += static_cast<double>(n_total) * (level[j] - grand) * (level[j] - grand);
  }
  double ss_cells = 0.0;  // group-specific block deviations: block + group × block
  for (std::size_t h = 0; h < a.groups; ++h) {
    for (std::size_t j = 0; j < k; ++j) {
      const double d = cell[h][j] - group[h];
      ss_cells += static_cast<double>(size_of[h]) * d * d;
    }
  }
  const double ss_interaction = ss_cells - ss_block;
  double ss_residual = 0.0;
  for (std::size_t i = 0; i < n_total; ++i) {
    const auto h = static_cast<std::size_t>(group_of[i]);
    for (std::size_t j = 0; j < k; ++j) {
      const double d = values[i][j] - person[i] - cell[h][j] + group[h];
      ss_residual += d * d;
    }
  }

  const double df_group = static_cast<double>(a.groups - 1);
  const double df_persons = static_cast<double>(n_total - a.groups);
  const double df_block = static_cast<double>(k - 1);
  const double df_interaction = df_group * df_block;
  const double df_residual = df_persons * df_block;
  if (!(ss_persons > 0.0) || !(ss_residual > 0.0)) {
    a.invalid_reason = "no variance within the groups to test the effects against";
    return a;
  }
  const double errors = ss_persons + ss_residual;
  a.group = Effect(ss_group, df_group, ss_persons, df_persons, errors);
  a.block = Effect(ss_block, df_block, ss_residual, df_residual, errors);
  a.interaction = Effect(ss_interaction, df_interaction, ss_residual, df_residual, errors);

  // Sphericity: the residual cross-products of the blocks within groups, in contrast space.
  const auto n = static_cast<Eigen::Index>(n_total);
  Eigen::MatrixXd residual(n, static_cast<Eigen::Index>(k));
  for (std::size_t i = 0; i < n_total; ++i) {
    const auto h = static_cast<std::size_t>(group_of[i]);
    for (std::size_t j = 0; j < k; ++j) {
      residual(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          values[i][j] - cell[h][j];
    }
  }
  const Eigen::MatrixXd t = Contrasts(k);
  const Eigen::MatrixXd b = t * (residual.transpose() * residual) * t.transpose();
  const double pp = df_block;
  const double df = df_persons;  // R's object$df
  const double trace = b.trace();
  const double trace_sq = (b * b).trace();
  Sphericity& s = a.sphericity;
  s.gg_epsilon = trace * trace / trace_sq / pp;
  s.hf_epsilon = ((df + 1.0) * pp * s.gg_epsilon - 2.0) / (pp * (df - pp * s.gg_epsilon));
  s.df = pp * (pp + 1.0) / 2.0 - 1.0;
  if (pp >= 2.0 && df >= pp) {
    const double det = b.determinant();
    if (det > 0.0) {
      // R's mauchly.test.SSD, term for term (its second-order term uses the number of levels,
      // k, where the contrasts' count appears elsewhere).
      const double log_w = std::log(det) - pp * std::log(trace / pp);
      const double rho = 1.0 - (2.0 * pp * pp + pp + 2.0) / (6.0 * pp * df);
      const double levels = static_cast<double>(k);
      const double w2 = (pp + 2.0) * (pp - 1.0) * (pp - 2.0) *
                        (2.0 * pp * pp * pp + 6.0 * pp * pp + 3.0 * levels + 2.0) /
                        (288.0 * (df * pp * rho) * (df * pp * rho));
      s.w = std::exp(log_w);
      s.chi2 = -df * rho * log_w;
      const double p1 = UpperChi2(s.chi2, s.df);
      const double p2 = UpperChi2(s.chi2, s.df + 4.0);
      s.p = p1 + w2 * (p2 - p1);
      s.valid = true;
    }
  }
  const double hf = std::min(1.0, s.hf_epsilon);
  for (AnovaEffect* e : {&a.block, &a.interaction}) {
    e->p_gg = UpperF(e->f, e->df1 * s.gg_epsilon, e->df2 * s.gg_epsilon);
    e->p_hf = UpperF(e->f, e->df1 * hf, e->df2 * hf);
  }
  a.valid = true;
  return a;
}

}  // namespace hsc::app::science
