#include "hsc/app/cli/science_comparisons.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <map>
#include <set>
#include <span>
#include <utility>

namespace hsc::app::science {
namespace {

constexpr int kTrialsPerBlock = 5;

// ---- the paper's numbers, transcribed from the Results section of the paper whose method
// this is (docs/ARCHITECTURE.md, opening) ----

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

// §"OCIP Study: Short-term Retention": week 2, control μ, SD; trained μ, SD; Student t
// (trained − control); df; p. Order: balance, time to success, error, ergodicity. Only the
// error and the ergodic metric have means and SDs.
struct RetentionRow {
  std::optional<double> mean_a, sd_a, mean_b, sd_b;
  double t, df, p;
};
const RetentionRow kPaperOcipRetention[] = {
    {{}, {}, {}, {}, 1.378, 988, 0.1687},
    {{}, {}, {}, {}, 1.301, 988, 0.1935},
    {0.629, 0.061, 0.621, 0.058, -1.963, 988, 0.0499},
    {0.751, 0.207, 0.705, 0.177, -3.701, 988, 2.266e-4},
};

// §"MIG Study: Skill Acquisition" (group, block, group × block per measure: F, df1, df2, p)
// and §"OCIP Study: Short-term Retention" (the same with MSE and Cohen's f). Order: balance,
// time to success, error, ergodicity. Empty where the paper gives only a bound or nothing.
struct PaperAnovaRow {
  PaperEffect group, block, interaction;
};
PaperEffect P(std::optional<double> f, double df1, double df2, std::optional<double> p,
              const char* p_text = "", std::optional<double> mse = {},
              std::optional<double> cohens_f = {}) {
  PaperEffect e;
  e.f = f;
  if (f) {
    e.df1 = df1;
    e.df2 = df2;
  }
  e.p = p;
  e.p_text = p_text;
  e.mse = mse;
  e.cohens_f = cohens_f;
  return e;
}
const PaperAnovaRow kPaperMigAnova[] = {
    {P({}, 1, 25, {}, ">0.05"), P(10.775, 11, 286, {}, "<2e-16"), P({}, 11, 286, {}, ">0.05")},
    {P(0.399, 1, 25, 0.533), P(9.848, 11, 286, 3.81e-15), P(2.222, 11, 286, 0.0135)},
    {P(1.560, 1, 25, 0.223), P(20.620, 11, 286, {}, "<2e-16"), P(2.575, 11, 286, 0.004)},
    {P(1.151, 1, 25, 0.294), P(18.311, 11, 286, {}, "<2e-16"), P(1.983, 11, 286, 0.030)},
};
const PaperAnovaRow kPaperOcipAnova[] = {
    {P(1.202, 1, 31, 0.28, "", 1.25, 0.08), P(2.018, 5, 155, 0.079, "", 0.44, 0.11),
     P(1.05, 5, 155, 0.39, "", 0.23, 0.08)},
    {P(0.334, 1, 31, 0.567, "", 103.4, 0.05), P(1.34, 5, 155, 0.25, "", 66.32, 0.09),
     P(1.34, 5, 155, 0.25, "", 66.50, 0.09)},
    {P(0.76, 1, 31, 0.39, "", 0.035, 0.15), P(4.336, 5, 155, 0.001, "", 0.011, 0.19),
     P(1.61, 5, 155, 0.16, "", 0.004, 0.12)},
    {P(1.056, 1, 31, 0.312, "", 0.49, 0.17), P(2.88, 5, 155, 0.0163, "", 0.08, 0.15),
     P(2.33, 5, 155, 0.045, "", 0.06, 0.14)},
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

// ---- selections of trials ----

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

// OCIP study roles by what each participant's first two sessions were: trained (OCIP, then
// unassisted), control (unassisted in both); the non-training group (unassisted, then OCIP) and
// anyone else take no part in the retention analyses.
enum class OcipRole { kNone, kTrained, kControl };

// The trials of the participant's second session (by session number), or empty.
std::vector<const Trial*> SecondSession(const Participant& p) {
  const auto sessions = BySession(p);
  if (sessions.size() < 2) return {};
  return std::next(sessions.begin())->second;
}

OcipRole OcipRoleOf(const Participant& p) {
  const auto sessions = BySession(p);
  if (sessions.size() < 2) return OcipRole::kNone;
  const auto& first = sessions.begin()->second;
  const auto& second = std::next(sessions.begin())->second;
  if (!AllAssisted(second, "none")) return OcipRole::kNone;
  if (AllAssisted(first, "ocip")) return OcipRole::kTrained;
  if (AllAssisted(first, "none")) return OcipRole::kControl;
  return OcipRole::kNone;
}

// ---- rows of two-group comparisons: trial-pooled and per participant ----

// One participant's values of each trial measure, in trial order (trials without it skipped).
using MeasureValues = std::array<std::vector<double>, 4>;
MeasureValues ValuesOf(const std::vector<const Trial*>& trials) {
  MeasureValues v;
  for (const Trial* t : trials) {
    for (std::size_t m = 0; m < 4; ++m) Push(v[m], kTrialMeasures[m].Of(*t));
  }
  return v;
}

using TestFunction = TTest (*)(std::span<const double>, std::span<const double>);

// The row of measure m between groups a and b (lists of participants' values): the test and d
// on the pooled trials, and the same on each participant's mean.
ComparisonRow GroupsRow(const char* name, const std::vector<MeasureValues>& a,
                        const std::vector<MeasureValues>& b, std::size_t m, TestFunction test) {
  std::vector<double> pooled_a, pooled_b, means_a, means_b;
  for (const MeasureValues& v : a) {
    pooled_a.insert(pooled_a.end(), v[m].begin(), v[m].end());
    if (!v[m].empty()) means_a.push_back(Mean(v[m]));
  }
  for (const MeasureValues& v : b) {
    pooled_b.insert(pooled_b.end(), v[m].begin(), v[m].end());
    if (!v[m].empty()) means_b.push_back(Mean(v[m]));
  }
  ComparisonRow row;
  row.measure = name;
  row.a = Summarize(pooled_a);
  row.b = Summarize(pooled_b);
  row.test = test(pooled_b, pooled_a);
  row.effect = CohensD(pooled_b, pooled_a);
  ParticipantMeans& pm = row.participant_means.emplace();
  pm.a = Summarize(means_a);
  pm.b = Summarize(means_b);
  pm.test = test(means_b, means_a);
  pm.effect = CohensD(means_b, means_a);
  return row;
}

// The success-rate row: one rate per participant already.
ComparisonRow RateRow(const std::vector<double>& a, const std::vector<double>& b,
                      TestFunction test) {
  ComparisonRow row;
  row.measure = kSuccess.name;
  row.a = Summarize(a);
  row.b = Summarize(b);
  row.test = test(b, a);
  row.effect = CohensD(b, a);
  return row;
}

constexpr const char* kIndependentEffect =
    "Cohen's d (pooled SD) of b − a, 95 % CI by inverting the noncentral t of Student's t";
constexpr const char* kPairedEffect =
    "Cohen's d_z (mean over SD of the differences b − a), 95 % CI by inverting the noncentral t";

// ---- correlation tables ----

// The one table of a correlation that has no assisted trial to correlate.
std::vector<CorrelationTable> NoAssistedTrialWithAPra(const char* title) {
  CorrelationTable empty;
  empty.title = title;
  empty.no_data = "no assisted trial with a PRA";
  std::vector<CorrelationTable> tables;
  tables.push_back(std::move(empty));
  return tables;
}

// One measure's correlation in `criterion`'s table, with the paper's figures beside it where the
// paper has them (its tables are of OCIP).
CorrelationRow RowBesideThePaper(const PaperCorrelation& paper, const std::string& criterion,
                                 const std::vector<double>& x, const std::vector<double>& y) {
  CorrelationRow row{paper.measure, paper.sign, Pearson(x, y), {}, {}};
  if (criterion == "ocip") {
    row.paper_r = paper.r;
    row.paper_p = paper.p;
  }
  return row;
}

}  // namespace

ComparisonTable OcipAssistance(const StudyData& data) {
  ComparisonTable table;
  table.title = "OCIP study: assisted vs unassisted session of each participant";
  table.a_label = "no assistance";
  table.b_label = "assistance (OCIP)";
  table.test_name = "paired t test";
  table.effect_name = kPairedEffect;
  std::vector<double> rate_a;
  std::vector<double> rate_b;
  std::array<std::vector<double>, 4> va;
  std::array<std::vector<double>, 4> vb;
  std::array<std::vector<double>, 4> means_a;  // per participant, over the paired trials
  std::array<std::vector<double>, 4> means_b;
  for (const Participant& p : data.participants) {
    const auto sessions = BySession(p);
    const std::vector<const Trial*>* assisted = nullptr;
    const std::vector<const Trial*>* unassisted = nullptr;
    for (const auto& [number, trials] : sessions) {
      if (assisted == nullptr && AllAssisted(trials, "ocip")) assisted = &trials;
      if (unassisted == nullptr && AllAssisted(trials, "none")) unassisted = &trials;
    }
    if (assisted == nullptr || unassisted == nullptr) continue;
    const double ra = MeanOf(*unassisted, kSuccess);
    const double rb = MeanOf(*assisted, kSuccess);
    if (std::isfinite(ra) && std::isfinite(rb)) {
      rate_a.push_back(ra);
      rate_b.push_back(rb);
    }
    const std::size_t pairs = std::min(assisted->size(), unassisted->size());
    for (std::size_t m = 0; m < 4; ++m) {
      std::vector<double> own_a, own_b;
      for (std::size_t k = 0; k < pairs; ++k) {
        const std::optional<double> a = kTrialMeasures[m].Of(*(*unassisted)[k]);
        const std::optional<double> b = kTrialMeasures[m].Of(*(*assisted)[k]);
        if (a && b) {
          own_a.push_back(*a);
          own_b.push_back(*b);
        }
      }
      va[m].insert(va[m].end(), own_a.begin(), own_a.end());
      vb[m].insert(vb[m].end(), own_b.begin(), own_b.end());
      if (!own_a.empty()) {
        means_a[m].push_back(Mean(own_a));
        means_b[m].push_back(Mean(own_b));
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
  ComparisonRow rate;
  rate.measure = kSuccess.name;
  rate.a = Summarize(rate_a);
  rate.b = Summarize(rate_b);
  rate.test = PairedTTest(rate_b, rate_a);
  rate.paper = paper(kPaperOcipAssist[0]);
  rate.effect = CohensDz(rate_b, rate_a);
  table.rows.push_back(std::move(rate));
  for (std::size_t m = 0; m < 4; ++m) {
    ComparisonRow row;
    row.measure = kTrialMeasures[m].name;
    row.a = Summarize(va[m]);
    row.b = Summarize(vb[m]);
    row.test = PairedTTest(vb[m], va[m]);
    row.paper = paper(kPaperOcipAssist[m + 1]);
    row.effect = CohensDz(vb[m], va[m]);
    ParticipantMeans& pm = row.participant_means.emplace();
    pm.a = Summarize(means_a[m]);
    pm.b = Summarize(means_b[m]);
    pm.test = PairedTTest(means_b[m], means_a[m]);
    pm.effect = CohensDz(means_b[m], means_a[m]);
    table.rows.push_back(std::move(row));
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
  table.effect_name = kIndependentEffect;
  std::vector<double> rate_a;
  std::vector<double> rate_b;
  std::vector<MeasureValues> va;
  std::vector<MeasureValues> vb;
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
    const double rate = MeanOf(set, kSuccess);
    if (std::isfinite(rate)) (role == MigRole::kTraining ? rate_b : rate_a).push_back(rate);
    (role == MigRole::kTraining ? vb : va).push_back(ValuesOf(set));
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
  table.rows.push_back(RateRow(rate_a, rate_b, &WelchTTest));
  for (std::size_t m = 0; m < 4; ++m) {
    ComparisonRow row = GroupsRow(kTrialMeasures[m].name, va, vb, m, &WelchTTest);
    if (set_number == 2) {
      const AssistRow& r = kPaperMigSet2[m];
      row.paper = {r.mean_a, r.sd_a, r.mean_b, r.sd_b, r.t, r.df, r.p, {}};
    } else if (set_number == 1) {
      const TestRow& r = kPaperMigSet1[m];
      row.paper.t = r.t;
      row.paper.df = r.df;
      row.paper.p = r.p;
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

ComparisonTable OcipRetention(const StudyData& data) {
  ComparisonTable table;
  table.title = "OCIP study: second session (retention), trained (OCIP in session 1) vs control";
  table.a_label = "control";
  table.b_label = "trained";
  table.test_name = "Student's t test (pooled variance)";
  table.effect_name = kIndependentEffect;
  std::vector<double> rate_a;
  std::vector<double> rate_b;
  std::vector<MeasureValues> va;
  std::vector<MeasureValues> vb;
  int trained = 0;
  int control = 0;
  for (const Participant& p : data.participants) {
    const OcipRole role = OcipRoleOf(p);
    if (role == OcipRole::kNone) continue;
    const bool is_trained = role == OcipRole::kTrained;
    (is_trained ? trained : control) += 1;
    const std::vector<const Trial*> second = SecondSession(p);
    const double rate = MeanOf(second, kSuccess);
    if (std::isfinite(rate)) (is_trained ? rate_b : rate_a).push_back(rate);
    (is_trained ? vb : va).push_back(ValuesOf(second));
  }
  if (trained == 0 || control == 0) {
    table.no_data =
        "needs participants trained with OCIP in session 1 and unassisted in session 2, and "
        "participants unassisted in both; found " +
        std::to_string(trained) + " and " + std::to_string(control);
    return table;
  }
  table.unit_of_analysis = std::to_string(trained) + " trained and " + std::to_string(control) +
                           " control participants; success rate per participant, the other "
                           "measures per trial of the second session";
  table.rows.push_back(RateRow(rate_a, rate_b, &StudentTTest));
  for (std::size_t m = 0; m < 4; ++m) {
    ComparisonRow row = GroupsRow(kTrialMeasures[m].name, va, vb, m, &StudentTTest);
    const RetentionRow& r = kPaperOcipRetention[m];
    row.paper = {r.mean_a, r.sd_a, r.mean_b, r.sd_b, r.t, r.df, r.p, {}};
    table.rows.push_back(std::move(row));
  }
  return table;
}

namespace {

// One participant's mean of each block of five trials of each of `sets`, or the first block that
// is not complete.
struct BlockMeans {
  std::vector<double> means;
  std::string missing;  ///< non-empty: "set 3 block 4 has 4 of 5 trials"
};
BlockMeans MeansOfBlocks(const std::vector<const Trial*>& trials, const std::vector<int>& sets,
                         const std::map<int, int>& blocks_of_set, const Measure& measure) {
  BlockMeans out;
  for (int set : sets) {
    const int blocks = blocks_of_set.at(set);
    std::vector<std::vector<double>> in(static_cast<std::size_t>(blocks));
    for (const Trial* t : trials) {
      const int b = (t->trial_number - 1) / kTrialsPerBlock;
      if (t->set_number != set || b >= blocks) continue;
      Push(in[static_cast<std::size_t>(b)], measure.Of(*t));
    }
    for (int b = 0; b < blocks; ++b) {
      const std::vector<double>& v = in[static_cast<std::size_t>(b)];
      if (v.size() != static_cast<std::size_t>(kTrialsPerBlock)) {
        out.missing = "set " + std::to_string(set) + " block " + std::to_string(b + 1) + " has " +
                      std::to_string(v.size()) + " of " + std::to_string(kTrialsPerBlock) +
                      " trials with the measure";
        return out;
      }
      out.means.push_back(Mean(v));
    }
  }
  return out;
}

// A participant in a block ANOVA: code, group (0 control, 1 training) and the trials.
struct AnovaMember {
  const Participant* participant;
  int group;
  std::vector<const Trial*> trials;
};

// The ANOVA tables of `members` over the blocks of five of `sets`: the number of blocks of a set
// is the largest trial number of that set among the members over five (a partial last block is
// left out), and a member without every block complete is dropped.
std::vector<AnovaTable> BlockAnovas(const std::string& title, const std::string& training_label,
                                    const std::string& without_members,
                                    const std::vector<AnovaMember>& members,
                                    const std::vector<int>& sets, const PaperAnovaRow* paper) {
  std::map<int, int> last_trial;
  for (int set : sets) last_trial[set] = 0;
  for (const AnovaMember& m : members) {
    for (const Trial* t : m.trials) {
      const auto it = last_trial.find(t->set_number);
      if (it != last_trial.end()) it->second = std::max(it->second, t->trial_number);
    }
  }
  std::map<int, int> blocks_of_set;
  std::vector<std::string> levels;
  std::string left_out;
  for (int set : sets) {
    blocks_of_set[set] = last_trial[set] / kTrialsPerBlock;
    for (int b = 1; b <= blocks_of_set[set]; ++b) {
      levels.push_back("set " + std::to_string(set) + " block " + std::to_string(b));
    }
    const int first_left_out = blocks_of_set[set] * kTrialsPerBlock + 1;
    if (first_left_out < last_trial[set]) {
      left_out += "; set " + std::to_string(set) + " trials " + std::to_string(first_left_out) +
                  "–" + std::to_string(last_trial[set]) + " (a partial block) left out";
    } else if (first_left_out == last_trial[set]) {
      left_out += "; set " + std::to_string(set) + " trial " + std::to_string(first_left_out) +
                  " (a partial block) left out";
    }
  }
  std::vector<AnovaTable> tables;
  for (std::size_t m = 0; m < 4; ++m) {
    AnovaTable table;
    table.title = title;
    table.measure = kTrialMeasures[m].name;
    table.training_label = training_label;
    table.levels = levels;
    table.design = std::to_string(levels.size()) + " blocks of " + std::to_string(kTrialsPerBlock) +
                   " trials within participants" + left_out;
    table.paper_group = paper[m].group;
    table.paper_block = paper[m].block;
    table.paper_interaction = paper[m].interaction;
    std::vector<std::vector<double>> values;
    std::vector<int> groups;
    for (const AnovaMember& member : members) {
      BlockMeans means = MeansOfBlocks(member.trials, sets, blocks_of_set, kTrialMeasures[m]);
      if (!means.missing.empty()) {
        table.dropped.push_back(member.participant->code + ": " + means.missing);
        continue;
      }
      (member.group == 1 ? table.training : table.control) += 1;
      values.push_back(std::move(means.means));
      groups.push_back(member.group);
    }
    if (members.empty()) {
      table.no_data = without_members;
    } else if (levels.size() < 2) {
      table.no_data = "needs two or more complete blocks of five trials";
    } else if (table.training == 0 || table.control == 0) {
      table.no_data = "needs training and control participants with every block complete; found " +
                      std::to_string(table.training) + " and " + std::to_string(table.control);
    } else {
      table.result = FitMixedAnova(values, groups, 2);
      if (!table.result.valid) table.no_data = table.result.invalid_reason;
    }
    tables.push_back(std::move(table));
  }
  return tables;
}

}  // namespace

std::vector<AnovaTable> MigAnova(const StudyData& data) {
  std::vector<AnovaMember> members;
  for (const Participant& p : data.participants) {
    const MigRole role = RoleOf(p);
    if (role == MigRole::kNone) continue;
    AnovaMember member{&p, role == MigRole::kTraining ? 1 : 0, {}};
    for (const Trial& t : p.trials) {
      if (t.session_number == p.trials.front().session_number) member.trials.push_back(&t);
    }
    members.push_back(std::move(member));
  }
  return BlockAnovas("MIG study: group (training, control) × block, sets 1 and 3", "training",
                     "needs participants with sets 1–3 whose set 2 was assisted by MIG and "
                     "participants whose set 2 was unassisted",
                     members, {1, 3}, kPaperMigAnova);
}

std::vector<AnovaTable> OcipAnova(const StudyData& data) {
  std::vector<AnovaMember> members;
  std::set<int> sets;
  for (const Participant& p : data.participants) {
    const OcipRole role = OcipRoleOf(p);
    if (role == OcipRole::kNone) continue;
    AnovaMember member{&p, role == OcipRole::kTrained ? 1 : 0, SecondSession(p)};
    for (const Trial* t : member.trials) sets.insert(t->set_number);
    members.push_back(std::move(member));
  }
  return BlockAnovas("OCIP study: group (trained, control) × block, second session", "trained",
                     "needs participants trained with OCIP in session 1 and unassisted in "
                     "session 2, and participants unassisted in both",
                     members, std::vector<int>(sets.begin(), sets.end()), kPaperOcipAnova);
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
        Push(values[m][{t.set_number, block}][g], kTrialMeasures[m].Of(t));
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
      if (t.assistance != "none" && t.pra()) {
        values[{t.assistance, "applied"}].push_back(*t.pra() * 100.0);
      }
      if (!t.shadow_criterion.empty() && t.shadow_pra()) {
        values[{t.shadow_criterion, "shadow"}].push_back(*t.shadow_pra() * 100.0);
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
    table.mig_minus_ocip_d = CohensD(mig->second, ocip->second);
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
    initial[0] = MeanOf(first, kSuccess);
    for (std::size_t m = 0; m < 4; ++m) initial[m + 1] = MeanOf(first, kTrialMeasures[m]);
    for (const Trial& t : p.trials) {
      if (t.assistance == "none" || !t.pra()) continue;
      Columns& c = by_criterion[t.assistance];
      const double pra = *t.pra() * 100.0;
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
  if (by_criterion.empty()) return NoAssistedTrialWithAPra("PRA against initial skill");
  std::vector<CorrelationTable> tables;
  for (const auto& [criterion, c] : by_criterion) {
    CorrelationTable table;
    table.title = "PRA of " + criterion + " against initial skill (first-set performance)";
    table.criterion = criterion;
    for (std::size_t m = 0; m < 5; ++m) {
      table.rows.push_back(RowBesideThePaper(kPaperInitialSkill[m], criterion, c.x[m], c.y[m]));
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
      if (t.assistance == "none" || !t.pra()) continue;
      auto& c = by_criterion[t.assistance];
      for (std::size_t m = 0; m < 4; ++m) {
        const std::optional<double> v = kTrialMeasures[m].Of(t);
        if (!v) continue;
        c[m].first.push_back(*v);
        c[m].second.push_back(*t.pra() * 100.0);
      }
    }
  }
  if (by_criterion.empty())
    return NoAssistedTrialWithAPra("PRA against the trial's own performance");
  std::vector<CorrelationTable> tables;
  for (const auto& [criterion, c] : by_criterion) {
    CorrelationTable table;
    table.title = "PRA of " + criterion + " against the same trial's performance";
    table.criterion = criterion;
    for (std::size_t m = 0; m < 4; ++m) {
      table.rows.push_back(
          RowBesideThePaper(kPaperCurrentPerformance[m], criterion, c[m].first, c[m].second));
    }
    tables.push_back(std::move(table));
  }
  return tables;
}

}  // namespace hsc::app::science
