#include "hsc/app/cli/science_comparisons.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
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
    const double ra = MeanOf(*unassisted, kSuccess);
    const double rb = MeanOf(*assisted, kSuccess);
    if (std::isfinite(ra) && std::isfinite(rb)) {
      rate_a.push_back(ra);
      rate_b.push_back(rb);
    }
    const std::size_t pairs = std::min(assisted->size(), unassisted->size());
    for (std::size_t k = 0; k < pairs; ++k) {
      for (std::size_t m = 0; m < 4; ++m) {
        const std::optional<double> a = kTrialMeasures[m].Of(*(*unassisted)[k]);
        const std::optional<double> b = kTrialMeasures[m].Of(*(*assisted)[k]);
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
    const double rate = MeanOf(set, kSuccess);
    if (std::isfinite(rate)) (role == MigRole::kTraining ? rate_b : rate_a).push_back(rate);
    for (const Trial* t : set) {
      for (std::size_t m = 0; m < 4; ++m) {
        Push(role == MigRole::kTraining ? vb[m] : va[m], kTrialMeasures[m].Of(*t));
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
