#include "hsc/app/cli/science_report.hpp"

#include <algorithm>
#include <atomic>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <utility>

#include "hsc/app/cli/station.hpp"
#include "hsc/app/session/trial_parameters.hpp"
#include "hsc/core/filter/offline_reevaluation.hpp"

namespace hsc::app::science {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kTrialsPerBlock = 5;

using Field = std::optional<double> storage::TrialMetrics::*;
struct Measure {
  const char* name;
  Field field;
};
const Measure kSuccess{"Success rate", &storage::TrialMetrics::success};
const Measure kBalance{"Balance time (s)", &storage::TrialMetrics::balance_time_s};
const Measure kTimeToSuccess{"Time to success (s)", &storage::TrialMetrics::time_to_success_s};
const Measure kError{"RMS error", &storage::TrialMetrics::rms_error};
const Measure kErgodic{"Ergodic metric", &storage::TrialMetrics::ergodic_metric};
const Measure kTrialMeasures[] = {kBalance, kTimeToSuccess, kError, kErgodic};

// ---- the paper's numbers, transcribed from the Results section of
// reference/hybrid-shared-control-paper.tex ----

// Table "tab:assist" (OCIP study, n = 40, paired t tests): no assistance μ, SD; assistance μ,
// SD; t; df; p.
struct AssistRow {
  double mean_a, sd_a, mean_b, sd_b, t, df, p;
};
constexpr AssistRow kPaperOcipAssist[] = {
    {0.348, 0.163, 0.792, 0.182, 12.314, 39, 5.162e-15},       // success rate
    {0.191, 0.411, 1.661, 1.913, 26.519, 1199, 2.541e-122},    // balance time
    {25.333, 7.648, 20.068, 7.824, -17.202, 1199, 1.926e-59},  // time to success
    {0.632, 0.062, 0.626, 0.102, -1.674, 1199, 9.477e-2},      // error
    {0.739, 0.191, 0.631, 0.283, -11.261, 1199, 4.954e-28},    // ergodicity
};

// §"Task-based Assistance", MIG study (with figure "fig: MIGbar"), set 2: control μ, SD;
// training μ, SD; Welch t (training − control); df; p. Order: balance, time to success, error,
// ergodicity.
constexpr AssistRow kPaperMigSet2[] = {
    {1.37, 1.78, 2.36, 3.47, 5.42, 832.55, 7.674e-8},
    {20.58, 8.84, 17.98, 9.79, -3.9174, 666.93, 9.87e-5},
    {0.636, 0.066, 0.605, 0.087, -5.925, 753.59, 4.738e-9},
    {0.441, 0.131, 0.398, 0.157, -4.2435, 707.63, 2.494e-5},
};
// The same section, set 1 (baseline): only t, df and p are reported.
struct TestRow {
  double t, df, p;
};
constexpr TestRow kPaperMigSet1[] = {
    {1.35, 793.22, 0.178},
    {0.063, 644.23, 0.9497},
    {-0.822, 749.28, 0.411},
    {-0.6631, 711.17, 0.507},
};

// Table "tab:initskill" (OCIP, PRA against the first session's performance) and table
// "tab:currperf" (OCIP, PRA against the same trial's performance): r and p as printed.
struct PaperCorrelation {
  const char* measure;
  char sign;
  double r;
  const char* p;
};
constexpr PaperCorrelation kPaperInitialSkill[] = {
    {"Success rate", '-', -0.235, "5.898e-09"},       {"Balance time (s)", '-', -0.427, "<2.2e-16"},
    {"Time to success (s)", '+', 0.2444, "1.29e-09"}, {"RMS error", '+', 0.302, "4.308e-14"},
    {"Ergodic metric", '+', 0.282, "2.078e-12"},
};
constexpr PaperCorrelation kPaperCurrentPerformance[] = {
    {"Balance time (s)", '-', -0.616, "<2.2e-16"},
    {"Time to success (s)", '+', 0.602, "<2.2e-16"},
    {"RMS error", '+', 0.677, "<2.2e-16"},
    {"Ergodic metric", '+', 0.706, "<2.2e-16"},
};

// ---- small helpers ----

double Mean(std::span<const double> v) {
  if (v.empty()) return kNaN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double TwoSidedP(double t, double df) {
  if (!std::isfinite(t)) return 0.0;
  const boost::math::students_t dist(df);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(t)));
}

void Push(std::vector<double>& to, const std::optional<double>& value, double scale = 1.0) {
  if (value) to.push_back(*value * scale);
}

std::map<int, std::vector<const Trial*>> BySession(const Participant& p) {
  std::map<int, std::vector<const Trial*>> sessions;
  for (const Trial& t : p.trials) sessions[t.session_number].push_back(&t);
  return sessions;
}

bool AllAssisted(const std::vector<const Trial*>& trials, const std::string& assistance) {
  return !trials.empty() && std::all_of(trials.begin(), trials.end(), [&](const Trial* t) {
    return t->assistance == assistance;
  });
}

// The trials of a participant's first set of their first session.
std::vector<const Trial*> FirstSet(const Participant& p) {
  std::vector<const Trial*> first;
  if (p.trials.empty()) return first;
  const int session = p.trials.front().session_number;
  const int set = p.trials.front().set_number;
  for (const Trial& t : p.trials) {
    if (t.session_number == session && t.set_number == set) first.push_back(&t);
  }
  return first;
}

double MeanOf(const std::vector<const Trial*>& trials, Field field) {
  std::vector<double> v;
  for (const Trial* t : trials) Push(v, t->metrics.*field);
  return Mean(v);
}

enum class MigRole { kNone, kTraining, kControl };

// Training: set 2 of the first session assisted by MIG; control: set 2 unassisted. Needs sets
// 1 to 3 in the first session.
MigRole RoleOf(const Participant& p) {
  if (p.trials.empty()) return MigRole::kNone;
  const int session = p.trials.front().session_number;
  std::vector<const Trial*> set2;
  bool has_set3 = false;
  for (const Trial& t : p.trials) {
    if (t.session_number != session) continue;
    if (t.set_number == 2) set2.push_back(&t);
    if (t.set_number == 3) has_set3 = true;
  }
  if (set2.empty() || !has_set3) return MigRole::kNone;
  if (AllAssisted(set2, "mig")) return MigRole::kTraining;
  if (AllAssisted(set2, "none")) return MigRole::kControl;
  return MigRole::kNone;
}

// Fixed decimals; by default small values (|v| < 0.1) get three significant digits instead.
std::string Num(double v, int decimals = 3) {
  if (!std::isfinite(v)) return "–";
  char buffer[64];
  if (decimals == 3 && v != 0.0 && std::abs(v) < 0.1) {
    std::snprintf(buffer, sizeof buffer, "%.3g", v);
    return buffer;
  }
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

// Degrees of freedom: whole numbers as such, Welch's fractional ones with two decimals.
std::string Df(double df) {
  if (!std::isfinite(df)) return "–";
  return df == std::floor(df) ? Num(df, 0) : Num(df, 2);
}

std::string Pval(double p) {
  if (!std::isfinite(p)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4g", p);
  return buffer;
}

std::string MeanSd(const Summary& s, int decimals = 3) {
  if (s.n == 0) return "–";
  return Num(s.mean, decimals) + " (" + Num(s.sd, decimals) + ")";
}

std::string MeanSd(const std::optional<double>& mean, const std::optional<double>& sd,
                   int decimals = 3) {
  if (!mean) return "–";
  return Num(*mean, decimals) + (sd ? " (" + Num(*sd, decimals) + ")" : "");
}

std::string TestText(const TTest& t) {
  if (!t.valid) return "– | – | –";
  return Num(t.t, 3) + " | " + Df(t.df) + " | " + Pval(t.p);
}

std::string Stars(double p) {
  if (p < 0.001) return "***";
  if (p < 0.01) return "**";
  if (p < 0.05) return "*";
  return "";
}

nlohmann::json ToJson(const Summary& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"sd", s.sd}};
}
nlohmann::json ToJson(const TTest& t) {
  if (!t.valid) return nullptr;
  return {{"t", t.t}, {"df", t.df}, {"p", t.p}};
}
nlohmann::json ToJson(const std::optional<double>& v) {
  if (!v) return nullptr;
  return *v;
}

}  // namespace

const std::array<const char*, kCriteria> kCriterionNames = {"MIG zero", "MIG controller",
                                                            "OCIP strict", "OCIP dead-band"};

// ---- loading ----

StudyData LoadStudyData(storage::Database& db, const std::string& study_code) {
  const StudyContext context = LoadStudy(db, study_code);
  StudyData data;
  data.study_code = context.study.code;
  for (const storage::ParticipantRecord& record : db.ListParticipants(context.study.id)) {
    Participant p;
    p.code = record.code;
    p.group = record.group_code;
    p.synthetic_skill = record.synthetic_skill;
    for (const storage::SessionRecord& s : db.ListSessions(record.id)) {
      // The last complete attempt of each set and trial number.
      std::map<std::pair<int, int>, storage::TrialRecord> latest;
      for (const storage::TrialRecord& t : db.ListTrialsOfSession(s.id)) {
        if (t.status != storage::TrialStatus::kComplete) continue;
        auto [it, inserted] = latest.try_emplace({t.set_number, t.trial_number}, t);
        if (!inserted && t.attempt > it->second.attempt) it->second = t;
      }
      for (const auto& [key, t] : latest) {
        Trial trial;
        trial.trial_id = t.id;
        trial.session_number = s.session_number;
        trial.set_number = t.set_number;
        trial.trial_number = t.trial_number;
        trial.assistance = t.assistance.empty() ? "none" : t.assistance;
        trial.shadow_criterion = t.shadow_criterion;
        trial.metrics = t.metrics;
        p.trials.push_back(std::move(trial));
      }
    }
    std::stable_sort(p.trials.begin(), p.trials.end(), [](const Trial& a, const Trial& b) {
      return std::tie(a.session_number, a.set_number, a.trial_number) <
             std::tie(b.session_number, b.set_number, b.trial_number);
    });
    data.participants.push_back(std::move(p));
  }
  return data;
}

// ---- statistics ----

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
  c.valid = true;
  return c;
}

// ---- the paper's comparisons ----

ComparisonTable OcipAssistance(const StudyData& data) {
  ComparisonTable table;
  table.title = "OCIP study: assisted vs unassisted session of each participant";
  table.a_label = "no assistance";
  table.b_label = "assistance (OCIP)";
  table.test_name = "paired t test";
  std::vector<double> rate_a;
  std::vector<double> rate_b;
  std::array<std::vector<double>, 4> va;
  std::array<std::vector<double>, 4> vb;
  for (const Participant& p : data.participants) {
    const auto sessions = BySession(p);
    const std::vector<const Trial*>* assisted = nullptr;
    const std::vector<const Trial*>* unassisted = nullptr;
    for (const auto& [number, trials] : sessions) {
      if (assisted == nullptr && AllAssisted(trials, "ocip")) assisted = &trials;
      if (unassisted == nullptr && AllAssisted(trials, "none")) unassisted = &trials;
    }
    if (assisted == nullptr || unassisted == nullptr) continue;
    const double ra = MeanOf(*unassisted, kSuccess.field);
    const double rb = MeanOf(*assisted, kSuccess.field);
    if (std::isfinite(ra) && std::isfinite(rb)) {
      rate_a.push_back(ra);
      rate_b.push_back(rb);
    }
    const std::size_t pairs = std::min(assisted->size(), unassisted->size());
    for (std::size_t k = 0; k < pairs; ++k) {
      for (std::size_t m = 0; m < 4; ++m) {
        const std::optional<double>& a = (*unassisted)[k]->metrics.*(kTrialMeasures[m].field);
        const std::optional<double>& b = (*assisted)[k]->metrics.*(kTrialMeasures[m].field);
        if (a && b) {
          va[m].push_back(*a);
          vb[m].push_back(*b);
        }
      }
    }
  }
  if (rate_a.empty()) {
    table.no_data = "no participant has both a session assisted by OCIP and an unassisted session";
    return table;
  }
  table.unit_of_analysis = std::to_string(rate_a.size()) + " participants (success rate), " +
                           std::to_string(va[0].size()) + " trial pairs (other measures)";
  auto paper = [](const AssistRow& r) {
    PaperValue v;
    v.mean_a = r.mean_a;
    v.sd_a = r.sd_a;
    v.mean_b = r.mean_b;
    v.sd_b = r.sd_b;
    v.t = r.t;
    v.df = r.df;
    v.p = r.p;
    return v;
  };
  table.rows.push_back({kSuccess.name, Summarize(rate_a), Summarize(rate_b),
                        PairedTTest(rate_b, rate_a), paper(kPaperOcipAssist[0])});
  for (std::size_t m = 0; m < 4; ++m) {
    table.rows.push_back({kTrialMeasures[m].name, Summarize(va[m]), Summarize(vb[m]),
                          PairedTTest(vb[m], va[m]), paper(kPaperOcipAssist[m + 1])});
  }
  return table;
}

ComparisonTable MigGroups(const StudyData& data, int set_number) {
  ComparisonTable table;
  table.title = "MIG study: set " + std::to_string(set_number) +
                ", training (MIG in set 2) vs control (unassisted set 2)";
  table.a_label = "control";
  table.b_label = "training";
  table.test_name = "Welch's t test";
  std::vector<double> rate_a;
  std::vector<double> rate_b;
  std::array<std::vector<double>, 4> va;
  std::array<std::vector<double>, 4> vb;
  int training = 0;
  int control = 0;
  for (const Participant& p : data.participants) {
    const MigRole role = RoleOf(p);
    if (role == MigRole::kNone) continue;
    (role == MigRole::kTraining ? training : control) += 1;
    std::vector<const Trial*> set;
    for (const Trial& t : p.trials) {
      if (t.session_number == p.trials.front().session_number && t.set_number == set_number) {
        set.push_back(&t);
      }
    }
    const double rate = MeanOf(set, kSuccess.field);
    if (std::isfinite(rate)) (role == MigRole::kTraining ? rate_b : rate_a).push_back(rate);
    for (const Trial* t : set) {
      for (std::size_t m = 0; m < 4; ++m) {
        Push(role == MigRole::kTraining ? vb[m] : va[m], t->metrics.*(kTrialMeasures[m].field));
      }
    }
  }
  if (training == 0 || control == 0) {
    table.no_data = "needs participants with sets 1–3 whose set 2 was assisted by MIG and " +
                    std::string("participants whose set 2 was unassisted; found ") +
                    std::to_string(training) + " and " + std::to_string(control);
    return table;
  }
  table.unit_of_analysis = std::to_string(training) + " training and " + std::to_string(control) +
                           " control participants; success rate per participant, the other "
                           "measures per trial";
  table.rows.push_back(
      {kSuccess.name, Summarize(rate_a), Summarize(rate_b), WelchTTest(rate_b, rate_a), {}});
  for (std::size_t m = 0; m < 4; ++m) {
    PaperValue paper;
    if (set_number == 2) {
      const AssistRow& r = kPaperMigSet2[m];
      paper = {r.mean_a, r.sd_a, r.mean_b, r.sd_b, r.t, r.df, r.p, {}};
    } else if (set_number == 1) {
      const TestRow& r = kPaperMigSet1[m];
      paper.t = r.t;
      paper.df = r.df;
      paper.p = r.p;
    }
    table.rows.push_back({kTrialMeasures[m].name, Summarize(va[m]), Summarize(vb[m]),
                          WelchTTest(vb[m], va[m]), paper});
  }
  return table;
}

std::vector<BlockTable> MigBlocks(const StudyData& data) {
  std::vector<BlockTable> tables;
  // [measure][set 1 or 3][block] → values of each group.
  std::array<std::map<std::pair<int, int>, std::array<std::vector<double>, 2>>, 4> values;
  bool any_training = false;
  bool any_control = false;
  for (const Participant& p : data.participants) {
    const MigRole role = RoleOf(p);
    if (role == MigRole::kNone) continue;
    const std::size_t g = role == MigRole::kTraining ? 0 : 1;
    (g == 0 ? any_training : any_control) = true;
    for (const Trial& t : p.trials) {
      if (t.session_number != p.trials.front().session_number) continue;
      if (t.set_number != 1 && t.set_number != 3) continue;
      const int block = (t.trial_number - 1) / kTrialsPerBlock + 1;
      for (std::size_t m = 0; m < 4; ++m) {
        Push(values[m][{t.set_number, block}][g], t.metrics.*(kTrialMeasures[m].field));
      }
    }
  }
  for (std::size_t m = 0; m < 4; ++m) {
    BlockTable table;
    table.measure = kTrialMeasures[m].name;
    if (!any_training || !any_control) {
      table.no_data = "needs MIG training and control participants with sets 1–3";
    } else {
      for (const auto& [key, groups] : values[m]) {
        table.rows.push_back({key.first, key.second, Summarize(groups[0]), Summarize(groups[1])});
      }
    }
    tables.push_back(std::move(table));
  }
  return tables;
}

PraTable PraByCriterion(const StudyData& data) {
  PraTable table;
  std::map<std::pair<std::string, std::string>, std::vector<double>> values;
  for (const Participant& p : data.participants) {
    for (const Trial& t : p.trials) {
      if (t.assistance != "none" && t.metrics.pra) {
        values[{t.assistance, "applied"}].push_back(*t.metrics.pra * 100.0);
      }
      if (!t.shadow_criterion.empty() && t.metrics.shadow_pra) {
        values[{t.shadow_criterion, "shadow"}].push_back(*t.metrics.shadow_pra * 100.0);
      }
    }
  }
  if (values.empty()) {
    table.no_data = "no trial has a PRA (no criterion was applied or shadowed)";
    return table;
  }
  for (const auto& [key, v] : values) table.rows.push_back({key.first, key.second, Summarize(v)});
  const auto mig = values.find({"mig", "applied"});
  const auto ocip = values.find({"ocip", "applied"});
  if (mig != values.end() && ocip != values.end()) {
    table.mig_minus_ocip = WelchTTest(mig->second, ocip->second);
  }
  return table;
}

std::vector<CorrelationTable> InitialSkillCorrelations(const StudyData& data) {
  // Per applied criterion: x values per measure (5 + synthetic skill) and the PRA.
  struct Columns {
    std::array<std::vector<double>, 5> x, y;
    std::vector<double> skill_x, skill_y;
  };
  std::map<std::string, Columns> by_criterion;
  for (const Participant& p : data.participants) {
    const std::vector<const Trial*> first = FirstSet(p);
    const bool first_unassisted = AllAssisted(first, "none");
    std::array<double, 5> initial{};
    initial[0] = MeanOf(first, kSuccess.field);
    for (std::size_t m = 0; m < 4; ++m) initial[m + 1] = MeanOf(first, kTrialMeasures[m].field);
    for (const Trial& t : p.trials) {
      if (t.assistance == "none" || !t.metrics.pra) continue;
      Columns& c = by_criterion[t.assistance];
      const double pra = *t.metrics.pra * 100.0;
      if (first_unassisted) {
        for (std::size_t m = 0; m < 5; ++m) {
          if (!std::isfinite(initial[m])) continue;
          c.x[m].push_back(initial[m]);
          c.y[m].push_back(pra);
        }
      }
      if (p.synthetic_skill) {
        c.skill_x.push_back(*p.synthetic_skill);
        c.skill_y.push_back(pra);
      }
    }
  }
  std::vector<CorrelationTable> tables;
  if (by_criterion.empty()) {
    CorrelationTable empty;
    empty.title = "PRA against initial skill";
    empty.no_data = "no assisted trial with a PRA";
    tables.push_back(std::move(empty));
    return tables;
  }
  for (const auto& [criterion, c] : by_criterion) {
    CorrelationTable table;
    table.title = "PRA of " + criterion + " against initial skill (first-set performance)";
    table.criterion = criterion;
    const bool paper = criterion == "ocip";
    for (std::size_t m = 0; m < 5; ++m) {
      const PaperCorrelation& pc = kPaperInitialSkill[m];
      CorrelationRow row{pc.measure, pc.sign, Pearson(c.x[m], c.y[m]), {}, {}};
      if (paper) {
        row.paper_r = pc.r;
        row.paper_p = pc.p;
      }
      table.rows.push_back(std::move(row));
    }
    table.rows.push_back({"Synthetic skill", '-', Pearson(c.skill_x, c.skill_y), {}, {}});
    if (c.x[0].empty() && c.skill_x.empty()) {
      table.no_data =
          "no assisted trial of a participant whose first set was unassisted, and "
          "no synthetic skill";
    }
    tables.push_back(std::move(table));
  }
  return tables;
}

std::vector<CorrelationTable> CurrentPerformanceCorrelations(const StudyData& data) {
  std::map<std::string, std::array<std::pair<std::vector<double>, std::vector<double>>, 4>>
      by_criterion;
  for (const Participant& p : data.participants) {
    for (const Trial& t : p.trials) {
      if (t.assistance == "none" || !t.metrics.pra) continue;
      auto& c = by_criterion[t.assistance];
      for (std::size_t m = 0; m < 4; ++m) {
        const std::optional<double>& v = t.metrics.*(kTrialMeasures[m].field);
        if (!v) continue;
        c[m].first.push_back(*v);
        c[m].second.push_back(*t.metrics.pra * 100.0);
      }
    }
  }
  std::vector<CorrelationTable> tables;
  if (by_criterion.empty()) {
    CorrelationTable empty;
    empty.title = "PRA against the trial's own performance";
    empty.no_data = "no assisted trial with a PRA";
    tables.push_back(std::move(empty));
    return tables;
  }
  for (const auto& [criterion, c] : by_criterion) {
    CorrelationTable table;
    table.title = "PRA of " + criterion + " against the same trial's performance";
    table.criterion = criterion;
    for (std::size_t m = 0; m < 4; ++m) {
      const PaperCorrelation& pc = kPaperCurrentPerformance[m];
      CorrelationRow row{pc.measure, pc.sign, Pearson(c[m].first, c[m].second), {}, {}};
      if (criterion == "ocip") {
        row.paper_r = pc.r;
        row.paper_p = pc.p;
      }
      table.rows.push_back(std::move(row));
    }
    tables.push_back(std::move(table));
  }
  return tables;
}

// ---- criteria on identical inputs ----

std::array<core::CriterionParams, kCriteria> ComparedCriteria(
    const core::SharedControlParams& recorded) {
  core::CriterionParams ocip;
  ocip.kind = core::CriterionKind::kOcip;
  for (const core::CriterionParams* c : {&recorded.criterion, &recorded.shadow}) {
    if (c->kind == core::CriterionKind::kOcip) {
      ocip.ocip_cone_angle_rad = c->ocip_cone_angle_rad;
      ocip.ocip_indifference_mps2 = c->ocip_indifference_mps2;
      break;
    }
  }
  std::array<core::CriterionParams, kCriteria> c;
  c[0].kind = core::CriterionKind::kMig;
  c[0].mig_nominal = core::MigNominal::kZero;
  c[1].kind = core::CriterionKind::kMig;
  c[1].mig_nominal = core::MigNominal::kController;
  c[2] = ocip;
  c[2].ocip_indifference_enabled = false;
  c[3] = ocip;
  c[3].ocip_indifference_enabled = true;
  return c;
}

namespace {

bool SameCriterion(const core::CriterionParams& a, const core::CriterionParams& b) {
  if (a.kind != b.kind) return false;
  if (a.kind == core::CriterionKind::kMig) return a.mig_nominal == b.mig_nominal;
  if (a.kind == core::CriterionKind::kOcip) {
    return a.ocip_cone_angle_rad == b.ocip_cone_angle_rad &&
           a.ocip_indifference_enabled == b.ocip_indifference_enabled &&
           (!a.ocip_indifference_enabled || a.ocip_indifference_mps2 == b.ocip_indifference_mps2);
  }
  return true;
}

}  // namespace

TrialCriteria ReEvaluateCriteria(const core::SharedControlParams& recorded,
                                 double pra_deadband_mps2,
                                 std::span<const storage::SampleRecord> samples) {
  std::vector<core::State> states(samples.size());
  std::vector<double> u_user(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const storage::SampleRecord& s = samples[i];
    states[i] << s.theta_rad, s.theta_dot_rad_s, s.x_c_m, s.x_c_dot_m_s;
    u_user[i] = s.u_user_m_s2;
  }
  const auto criteria = ComparedCriteria(recorded);
  TrialCriteria result;
  for (double u : u_user) {
    if (std::abs(u) > pra_deadband_mps2) ++result.actions;
  }
  bool checked = false;
  bool reproduced = true;
  for (int pass = 0; pass < 2; ++pass) {
    core::SharedControlParams params = recorded;
    params.criterion = criteria[static_cast<std::size_t>(2 * pass)];
    params.shadow = criteria[static_cast<std::size_t>(2 * pass + 1)];
    const std::vector<core::Decision> decisions = core::ReEvaluateTrial(params, states, u_user);
    // The recorded applied and shadow decisions, when this pass evaluated the same criterion.
    for (int k = 0; k < 2; ++k) {
      const core::CriterionParams& evaluated = k == 0 ? params.criterion : params.shadow;
      const bool as_applied = recorded.criterion.kind != core::CriterionKind::kNone &&
                              SameCriterion(recorded.criterion, evaluated);
      const bool as_shadow = recorded.shadow.kind != core::CriterionKind::kNone &&
                             SameCriterion(recorded.shadow, evaluated);
      checked = checked || as_applied || as_shadow;
      int& rejected = result.rejected[static_cast<std::size_t>(2 * pass + k)];
      for (std::size_t i = 0; i < decisions.size(); ++i) {
        const core::Decision& d = decisions[i];
        const bool accepted = k == 0 ? d.accepted : d.shadow_accepted;
        const double value = k == 0 ? d.criterion_value : d.shadow_value;
        if (std::abs(u_user[i]) > pra_deadband_mps2 && !accepted) ++rejected;
        if (as_applied && (accepted != samples[i].accepted ||
                           value != samples[i].criterion_value.value_or(kNaN))) {
          reproduced = false;
        }
        if (as_shadow && (accepted != samples[i].shadow_accepted.value_or(!accepted) ||
                          value != samples[i].shadow_value.value_or(kNaN))) {
          reproduced = false;
        }
      }
    }
  }
  if (checked) result.reproduced_live = reproduced;
  return result;
}

CriteriaComparison CompareCriteria(const StudyData& data,
                                   const std::vector<std::vector<TrialCriteria>>& per_participant) {
  CriteriaComparison comparison;
  const bool synthetic =
      !data.participants.empty() &&
      std::all_of(data.participants.begin(), data.participants.end(),
                  [](const Participant& p) { return p.synthetic_skill.has_value(); });
  comparison.skill_source = synthetic ? "synthetic skill" : "set-1 success rate";
  struct Entry {
    double skill;
    std::size_t index;
  };
  std::vector<Entry> entries;
  for (std::size_t i = 0; i < data.participants.size() && i < per_participant.size(); ++i) {
    const Participant& p = data.participants[i];
    for (const TrialCriteria& t : per_participant[i]) {
      ++comparison.trials_reevaluated;
      if (t.reproduced_live) {
        ++comparison.live_checked;
        if (*t.reproduced_live) ++comparison.live_reproduced;
      }
    }
    if (per_participant[i].empty()) continue;
    const double skill = synthetic ? *p.synthetic_skill : MeanOf(FirstSet(p), kSuccess.field);
    if (std::isfinite(skill)) entries.push_back({skill, i});
  }
  if (entries.empty()) {
    comparison.no_data = "no recorded trial to re-evaluate";
    return comparison;
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.skill < b.skill; });
  const std::size_t bins = std::min<std::size_t>(3, entries.size());
  static const char* const kNames[3][3] = {{"all", "", ""},
                                           {"lower half", "upper half", ""},
                                           {"low tercile", "middle tercile", "high tercile"}};
  auto make_bin = [&](std::size_t begin, std::size_t end, const std::string& name) {
    CriteriaBin bin;
    bin.label = name + ": " + comparison.skill_source + " " + Num(entries[begin].skill, 2) + "–" +
                Num(entries[end - 1].skill, 2);
    bin.participants = static_cast<int>(end - begin);
    std::array<std::vector<double>, kCriteria> pra;
    std::array<long, kCriteria> rejected{};
    long actions = 0;
    for (std::size_t e = begin; e < end; ++e) {
      for (const TrialCriteria& t : per_participant[entries[e].index]) {
        if (t.actions == 0) continue;
        ++bin.trials;
        actions += t.actions;
        for (std::size_t c = 0; c < kCriteria; ++c) {
          rejected[c] += t.rejected[c];
          pra[c].push_back(100.0 * t.rejected[c] / t.actions);
        }
      }
    }
    for (std::size_t c = 0; c < kCriteria; ++c) {
      bin.pra_percent[c] = Summarize(pra[c]);
      bin.pooled_percent[c] =
          actions > 0 ? 100.0 * static_cast<double>(rejected[c]) / static_cast<double>(actions)
                      : kNaN;
    }
    for (std::size_t m = 0; m < 2; ++m) {
      for (std::size_t o = 0; o < 2; ++o) {
        bin.mig_minus_ocip[m][o] = PairedTTest(pra[m], pra[2 + o]);
        bin.mean_difference[m][o] = bin.pra_percent[m].mean - bin.pra_percent[2 + o].mean;
      }
    }
    return bin;
  };
  std::size_t begin = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    const std::size_t size = entries.size() / bins + (b < entries.size() % bins ? 1 : 0);
    comparison.bins.push_back(make_bin(begin, begin + size, kNames[bins - 1][b]));
    begin += size;
  }
  if (bins > 1) comparison.bins.push_back(make_bin(0, entries.size(), "all"));
  return comparison;
}

CriteriaComparison CompareCriteriaOnDatabase(storage::Database& db, const StudyData& data, int jobs,
                                             std::ostream* progress) {
  struct Job {
    std::size_t participant, trial;
    core::SharedControlParams params;
    double deadband = 0.5;
    std::vector<storage::SampleRecord> samples;
  };
  std::vector<std::vector<TrialCriteria>> results(data.participants.size());
  std::vector<std::pair<std::size_t, std::size_t>> all;
  for (std::size_t i = 0; i < data.participants.size(); ++i) {
    results[i].resize(data.participants[i].trials.size());
    for (std::size_t j = 0; j < data.participants[i].trials.size(); ++j) all.emplace_back(i, j);
  }
  const std::size_t workers = static_cast<std::size_t>(std::max(1, jobs));
  const std::size_t batch_size = 16 * workers;
  for (std::size_t start = 0; start < all.size(); start += batch_size) {
    std::vector<Job> batch;
    for (std::size_t k = start; k < std::min(all.size(), start + batch_size); ++k) {
      const auto [i, j] = all[k];
      const storage::TrialRecord record = db.GetTrial(data.participants[i].trials[j].trial_id);
      Job job{i, j, SharedControlFromJson(record.parameters_json), 0.5, {}};
      const nlohmann::json parameters = nlohmann::json::parse(record.parameters_json);
      job.deadband = parameters.at("metrics").at("pra_deadband_mps2").get<double>();
      job.samples = db.LoadSamples(record.id);
      batch.push_back(std::move(job));
    }
    std::atomic<std::size_t> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto work = [&] {
      for (std::size_t k = next++; k < batch.size(); k = next++) {
        try {
          const Job& job = batch[k];
          results[job.participant][job.trial] =
              ReEvaluateCriteria(job.params, job.deadband, job.samples);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(failure_mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    };
    std::vector<std::thread> threads;
    for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
    if (failure) std::rethrow_exception(failure);
    if (progress != nullptr) {
      *progress << "re-evaluated " << std::min(all.size(), start + batch_size) << " of "
                << all.size() << " trials\n"
                << std::flush;
    }
  }
  return CompareCriteria(data, results);
}

// ---- the whole report ----

ScienceReport ComputeScienceReport(const StudyData& data) {
  ScienceReport report;
  report.study_code = data.study_code;
  report.participants = static_cast<int>(data.participants.size());
  for (const Participant& p : data.participants) report.trials += static_cast<int>(p.trials.size());
  report.ocip_assistance = OcipAssistance(data);
  report.mig_set1 = MigGroups(data, 1);
  report.mig_set2 = MigGroups(data, 2);
  report.mig_blocks = MigBlocks(data);
  report.pra = PraByCriterion(data);
  report.initial_skill = InitialSkillCorrelations(data);
  report.current_performance = CurrentPerformanceCorrelations(data);
  return report;
}

namespace {

void WriteComparison(std::ostringstream& md, const ComparisonTable& table,
                     const std::string& paper_source) {
  md << "### " << table.title << "\n\n";
  if (!table.no_data.empty()) {
    md << "No data: " << table.no_data << ".\n\n";
    return;
  }
  md << "n = " << table.unit_of_analysis << ". Δμ = " << table.b_label << " − " << table.a_label
     << "; " << table.test_name << " of the same difference (* p < 0.05, ** p < 0.01, *** p < "
     << "0.001). Paper: " << paper_source << ".\n\n";
  md << "| Measure | " << table.a_label << " μ (SD) | " << table.b_label
     << " μ (SD) | Δμ | t | df | p | paper " << table.a_label << " μ (SD) | paper " << table.b_label
     << " μ (SD) | paper Δμ | paper t | paper df | paper p |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ComparisonRow& r : table.rows) {
    const double delta = r.b.mean - r.a.mean;
    md << "| " << r.measure << " | " << MeanSd(r.a) << " | " << MeanSd(r.b) << " | " << Num(delta)
       << (r.test.valid ? Stars(r.test.p) : "") << " | " << TestText(r.test) << " | "
       << MeanSd(r.paper.mean_a, r.paper.sd_a) << " | " << MeanSd(r.paper.mean_b, r.paper.sd_b)
       << " | " << (r.paper.mean_a && r.paper.mean_b ? Num(*r.paper.mean_b - *r.paper.mean_a) : "–")
       << (r.paper.p ? Stars(*r.paper.p) : "") << " | " << (r.paper.t ? Num(*r.paper.t) : "–")
       << " | " << (r.paper.df ? Df(*r.paper.df) : "–") << " | "
       << (r.paper.p ? Pval(*r.paper.p) : "–") << " |\n";
  }
  md << "\n";
}

void WriteCorrelations(std::ostringstream& md, const std::vector<CorrelationTable>& tables,
                       const std::string& paper_source) {
  for (const CorrelationTable& table : tables) {
    md << "### " << table.title << "\n\n";
    if (!table.no_data.empty()) {
      md << "No data: " << table.no_data << ".\n\n";
      continue;
    }
    md << "Pearson's r of the trial's PRA (%) with the measure; two-sided p. Paper: "
       << (table.criterion == "ocip" ? paper_source : "reports these correlations for OCIP only")
       << ".\n\n";
    md << "| Measure | expected sign | n | r | p | sign as expected | paper r | paper p |\n";
    md << "|---|---|---|---|---|---|---|---|\n";
    for (const CorrelationRow& row : table.rows) {
      const Correlation& c = row.result;
      const bool as_expected = c.valid && ((row.expected_sign == '-') ? c.r < 0.0 : c.r > 0.0);
      md << "| " << row.measure << " | " << row.expected_sign << " | " << c.n << " | "
         << (c.valid ? Num(c.r) : "–") << " | " << (c.valid ? Pval(c.p) : "–") << " | "
         << (c.valid ? (as_expected ? "yes" : "no") : "–") << " | "
         << (row.paper_r ? Num(*row.paper_r) : "–") << " | "
         << (row.paper_p.empty() ? "–" : row.paper_p) << " |\n";
    }
    md << "\n";
  }
}

}  // namespace

std::string FormatMarkdown(const ScienceReport& report) {
  std::ostringstream md;
  md << "# Science report: study " << report.study_code << "\n\n";
  md << report.participants << " participants, " << report.trials
     << " complete trials (the last complete attempt of each). Means (SD); PRA in percent of "
        "actions. Paper values are transcribed from the reference paper's Results section; "
        "\"–\" where it reports none. The ergodic metric is computed on ARCHITECTURE §3's domain "
        "(θ in [−π, π], θ̇ in [−10, 10] rad/s); the paper states no domain or normalisation, "
        "and on a unit square the same trajectories score 40π ≈ 126 times higher (core/README.md): "
        "compare its differences and tests with the paper's, not its means.\n\n";

  md << "## 1. Assistance: OCIP study\n\n";
  WriteComparison(md, report.ocip_assistance,
                  "Table \"tab:assist\" (n = 40, paired t tests; success rate df 39)");

  md << "## 2. Assistance and training: MIG study\n\n";
  WriteComparison(md, report.mig_set2,
                  "§Task-based Assistance, MIG study (Welch t tests, trials pooled per group)");
  WriteComparison(md, report.mig_set1, "§Task-based Assistance, MIG study baseline (t and p only)");
  md << "### MIG study: sets 1 and 3 by blocks of five trials\n\n";
  md << "Mean (SD) over the group's trials in each block. Paper: figure \"fig:MIGanova\" only "
        "(no numbers); its ANOVAs found block significant for every measure and the group × "
        "block interaction significant for time to success (p = 0.0135), RMS error (p = 0.004) "
        "and the ergodic metric (p = 0.030), not for balance time.\n\n";
  for (const BlockTable& table : report.mig_blocks) {
    md << "**" << table.measure << "**";
    if (!table.no_data.empty()) {
      md << ": no data: " << table.no_data << ".\n\n";
      continue;
    }
    md << "\n\n| set | block | trials | training μ (SD) | control μ (SD) "
          "|\n|---|---|---|---|---|\n";
    for (const BlockRow& r : table.rows) {
      md << "| " << r.set_number << " | " << r.block << " (trials " << 5 * (r.block - 1) + 1 << "–"
         << 5 * r.block << ") | " << r.training.n << " / " << r.control.n << " | "
         << MeanSd(r.training) << " | " << MeanSd(r.control) << " |\n";
    }
    md << "\n";
  }

  md << "## 3. PRA of MIG vs OCIP (as recorded)\n\n";
  if (!report.pra.no_data.empty()) {
    md << "No data: " << report.pra.no_data << ".\n\n";
  } else {
    md << "| criterion | applied or shadow | trials | PRA % μ (SD) |\n|---|---|---|---|\n";
    for (const PraRow& r : report.pra.rows) {
      md << "| " << r.criterion << " | " << r.source << " | " << r.pra_percent.n << " | "
         << MeanSd(r.pra_percent, 1) << " |\n";
    }
    md << "\nPaper (§Acceptance Criteria): in the MIG study the criterion was met much more "
          "often and actions were rejected less often than in the OCIP study (no numbers "
          "given). ";
    if (report.pra.mig_minus_ocip.valid) {
      md << "Here, applied MIG − applied OCIP: Welch t = " << Num(report.pra.mig_minus_ocip.t)
         << ", df = " << Df(report.pra.mig_minus_ocip.df)
         << ", p = " << Pval(report.pra.mig_minus_ocip.p)
         << "; MIG rejects less often: " << (report.pra.mig_minus_ocip.t < 0.0 ? "yes" : "no")
         << ".\n\n";
    } else {
      md << "Here: not both criteria were applied in this study, so the recorded PRAs cannot be "
            "compared; see section 5 for both criteria on the same trials.\n\n";
    }
  }

  md << "## 4. PRA against skill and performance\n\n";
  WriteCorrelations(md, report.initial_skill, "Table \"tab:initskill\" (OCIP)");
  WriteCorrelations(md, report.current_performance, "Table \"tab:currperf\" (OCIP)");

  md << "## 5. Criteria compared on identical inputs (offline re-evaluation)\n\n";
  if (!report.criteria) {
    md << "Not computed (--skip-criteria).\n\n";
  } else if (!report.criteria->no_data.empty()) {
    md << "No data: " << report.criteria->no_data << ".\n\n";
  } else {
    const CriteriaComparison& c = *report.criteria;
    md << "Every complete trial's recorded states and u_user judged by each criterion, the "
          "nominal controller re-run along the recorded states (the trajectory is the recorded "
          "one, whichever criterion was live). PRA % per trial with at least one action; "
          "pooled = Σ rejected / Σ actions. Skill bins by "
       << c.skill_source << ". " << c.trials_reevaluated << " trials re-evaluated; the live "
       << "decisions were reproduced exactly on " << c.live_reproduced << " of " << c.live_checked
       << " trials whose recorded applied or shadow criterion is one of the "
       << "four.\n\n";
    md << "| skill bin | participants | trials |";
    for (const char* name : kCriterionNames) md << " " << name << " μ (SD) [pooled] |";
    md << "\n|---|---|---|---|---|---|---|\n";
    for (const CriteriaBin& b : c.bins) {
      md << "| " << b.label << " | " << b.participants << " | " << b.trials << " |";
      for (std::size_t k = 0; k < kCriteria; ++k) {
        md << " " << MeanSd(b.pra_percent[k], 1) << " [" << Num(b.pooled_percent[k], 1) << "] |";
      }
      md << "\n";
    }
    md << "\nDoes MIG reject less often than OCIP (the paper's finding)? Paired over the same "
          "trials, Δ = MIG − OCIP in percentage points:\n\n";
    md << "| skill bin | comparison | Δ PRA (pp) | t | df | p | MIG rejects less often |\n";
    md << "|---|---|---|---|---|---|---|\n";
    for (const CriteriaBin& b : c.bins) {
      for (std::size_t m = 0; m < 2; ++m) {
        for (std::size_t o = 0; o < 2; ++o) {
          const double d = b.mean_difference[m][o];
          md << "| " << b.label << " | " << kCriterionNames[m] << " vs " << kCriterionNames[2 + o]
             << " | " << Num(d, 1) << " | " << TestText(b.mig_minus_ocip[m][o]) << " | "
             << (std::isfinite(d) ? (d < 0.0 ? "yes" : "no") : "–") << " |\n";
        }
      }
    }
    md << "\n";
  }
  return md.str();
}

std::string FormatJson(const ScienceReport& report) {
  using nlohmann::json;
  auto comparison = [](const ComparisonTable& t) {
    json j = {{"title", t.title}, {"a", t.a_label}, {"b", t.b_label}, {"test", t.test_name}};
    if (!t.no_data.empty()) {
      j["no_data"] = t.no_data;
      return j;
    }
    j["n"] = t.unit_of_analysis;
    j["rows"] = json::array();
    for (const ComparisonRow& r : t.rows) {
      j["rows"].push_back({{"measure", r.measure},
                           {"a", ToJson(r.a)},
                           {"b", ToJson(r.b)},
                           {"delta", r.b.mean - r.a.mean},
                           {"test", ToJson(r.test)},
                           {"paper",
                            {{"mean_a", ToJson(r.paper.mean_a)},
                             {"sd_a", ToJson(r.paper.sd_a)},
                             {"mean_b", ToJson(r.paper.mean_b)},
                             {"sd_b", ToJson(r.paper.sd_b)},
                             {"t", ToJson(r.paper.t)},
                             {"df", ToJson(r.paper.df)},
                             {"p", ToJson(r.paper.p)}}}});
    }
    return j;
  };
  auto correlations = [](const std::vector<CorrelationTable>& tables) {
    json list = json::array();
    for (const CorrelationTable& t : tables) {
      json j = {{"title", t.title}, {"criterion", t.criterion}};
      if (!t.no_data.empty()) j["no_data"] = t.no_data;
      j["rows"] = json::array();
      for (const CorrelationRow& r : t.rows) {
        j["rows"].push_back({{"measure", r.measure},
                             {"expected_sign", std::string(1, r.expected_sign)},
                             {"n", r.result.n},
                             {"r", r.result.valid ? json(r.result.r) : json(nullptr)},
                             {"p", r.result.valid ? json(r.result.p) : json(nullptr)},
                             {"paper_r", ToJson(r.paper_r)},
                             {"paper_p", r.paper_p.empty() ? json(nullptr) : json(r.paper_p)}});
      }
      list.push_back(std::move(j));
    }
    return list;
  };
  json j;
  j["study"] = report.study_code;
  j["participants"] = report.participants;
  j["trials"] = report.trials;
  j["ocip_assistance"] = comparison(report.ocip_assistance);
  j["mig_set1"] = comparison(report.mig_set1);
  j["mig_set2"] = comparison(report.mig_set2);
  j["mig_blocks"] = json::array();
  for (const BlockTable& t : report.mig_blocks) {
    json b = {{"measure", t.measure}};
    if (!t.no_data.empty()) b["no_data"] = t.no_data;
    b["rows"] = json::array();
    for (const BlockRow& r : t.rows) {
      b["rows"].push_back({{"set", r.set_number},
                           {"block", r.block},
                           {"training", ToJson(r.training)},
                           {"control", ToJson(r.control)}});
    }
    j["mig_blocks"].push_back(std::move(b));
  }
  j["pra"] = {{"rows", json::array()}, {"mig_minus_ocip", ToJson(report.pra.mig_minus_ocip)}};
  if (!report.pra.no_data.empty()) j["pra"]["no_data"] = report.pra.no_data;
  for (const PraRow& r : report.pra.rows) {
    j["pra"]["rows"].push_back(
        {{"criterion", r.criterion}, {"source", r.source}, {"pra_percent", ToJson(r.pra_percent)}});
  }
  j["initial_skill"] = correlations(report.initial_skill);
  j["current_performance"] = correlations(report.current_performance);
  if (report.criteria) {
    const CriteriaComparison& c = *report.criteria;
    json k = {{"skill_source", c.skill_source},
              {"trials_reevaluated", c.trials_reevaluated},
              {"live_checked", c.live_checked},
              {"live_reproduced", c.live_reproduced},
              {"bins", json::array()}};
    if (!c.no_data.empty()) k["no_data"] = c.no_data;
    for (const CriteriaBin& b : c.bins) {
      json bin = {{"label", b.label}, {"participants", b.participants}, {"trials", b.trials}};
      for (std::size_t i = 0; i < kCriteria; ++i) {
        bin["criteria"][kCriterionNames[i]] = {{"pra_percent", ToJson(b.pra_percent[i])},
                                               {"pooled_percent", b.pooled_percent[i]}};
      }
      for (std::size_t m = 0; m < 2; ++m) {
        for (std::size_t o = 0; o < 2; ++o) {
          const std::string name = std::string(kCriterionNames[m]) + " - " + kCriterionNames[2 + o];
          bin["mig_minus_ocip"][name] = {{"mean_difference_pp", b.mean_difference[m][o]},
                                         {"test", ToJson(b.mig_minus_ocip[m][o])},
                                         {"mig_rejects_less", b.mean_difference[m][o] < 0.0}};
        }
      }
      k["bins"].push_back(std::move(bin));
    }
    j["criteria"] = std::move(k);
  } else {
    j["criteria"] = nullptr;
  }
  return j.dump(2);
}

int RunScienceReport(const ScienceOptions& options, std::ostream& out) {
  if (options.jobs < 1) {
    throw CommandError("--jobs " + std::to_string(options.jobs) + ": expected 1 or more");
  }
  storage::Database db = OpenStation(options.db_path, "hsc report");
  const StudyData data = LoadStudyData(db, options.study);
  ScienceReport report = ComputeScienceReport(data);
  if (options.criteria) {
    report.criteria = CompareCriteriaOnDatabase(db, data, options.jobs, options.progress);
  }
  std::filesystem::create_directories(options.out_dir);
  const std::string markdown = FormatMarkdown(report);
  {
    std::ofstream file(options.out_dir / "science-report.md");
    file << markdown;
    if (!file)
      throw CommandError("cannot write " + (options.out_dir / "science-report.md").string());
  }
  {
    std::ofstream file(options.out_dir / "science-report.json");
    file << FormatJson(report) << "\n";
    if (!file) {
      throw CommandError("cannot write " + (options.out_dir / "science-report.json").string());
    }
  }
  out << markdown;
  out << "Wrote " << (options.out_dir / "science-report.md").string() << " and "
      << (options.out_dir / "science-report.json").string() << "\n";
  return 0;
}

}  // namespace hsc::app::science
