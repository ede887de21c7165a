#include "hsc/app/cli/science_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "hsc/app/cli/session_command.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/cli/station_commands.hpp"
#include "hsc/app/session/trial_parameters.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app::science {
namespace {

// Two-sided p of Student's t with 2 degrees of freedom, in closed form (independent of
// Boost.Math): p = 1 − |t| / √(2 + t²).
double PTwoDf(double t) {
  return 1.0 - std::abs(t) / std::sqrt(2.0 + t * t);
}

Trial MakeTrial(int session, int set, int number, const std::string& assistance, double balance,
                double success, std::optional<double> pra = std::nullopt) {
  Trial t;
  t.session_number = session;
  t.set_number = set;
  t.trial_number = number;
  t.assistance = assistance;
  t.metrics.balance_time_s = balance;
  t.metrics.success = success;
  t.metrics.time_to_success_s = 30.0 - balance;
  t.metrics.rms_error = 0.5;
  t.metrics.ergodic_metric = 0.4;
  t.metrics.pra = pra;
  return t;
}

// Four MIG-study participants: training T1, T2 (set 2 assisted by MIG), control C1, C2. Sets 1
// and 3 have ten trials, set 2 two. Balance time: T1 1 then 2 (trials 1–5, 6–10), T2 3 then 4,
// controls 0; set 2: T1 {2, 4}, T2 {6, 8}, C1 {1, 1}, C2 {3, 3}.
StudyData MigStudy() {
  StudyData data;
  data.study_code = "mig-test";
  const struct {
    const char* code;
    bool training;
    double first_half, second_half;
    double set2[2];
    double success2[2];
  } people[] = {{"T1", true, 1, 2, {2, 4}, {1, 1}},
                {"T2", true, 3, 4, {6, 8}, {1, 0}},
                {"C1", false, 0, 0, {1, 1}, {0, 0}},
                {"C2", false, 0, 0, {3, 3}, {1, 0}}};
  for (const auto& who : people) {
    Participant p;
    p.code = who.code;
    p.group = who.training ? "training" : "control";
    for (int set : {1, 2, 3}) {
      const int trials = set == 2 ? 2 : 10;
      for (int k = 1; k <= trials; ++k) {
        if (set == 2) {
          p.trials.push_back(MakeTrial(1, 2, k, who.training ? "mig" : "none", who.set2[k - 1],
                                       who.success2[k - 1],
                                       who.training ? std::optional<double>(0.1) : std::nullopt));
        } else {
          p.trials.push_back(
              MakeTrial(1, set, k, "none", k <= 5 ? who.first_half : who.second_half, 0.0));
        }
      }
    }
    data.participants.push_back(std::move(p));
  }
  return data;
}

// Two OCIP-study participants: P1 assisted in session 1, P2 in session 2; three trials each.
// Balance: P1 assisted {2, 3, 4}, unassisted {1, 1, 1}; P2 assisted {1, 2, 3}, unassisted
// {0, 1, 2}. Success: P1 assisted {1, 1, 0}, unassisted {0, 0, 0}; P2 assisted {1, 1, 1},
// unassisted {1, 0, 0}.
StudyData OcipStudy() {
  StudyData data;
  data.study_code = "ocip-test";
  Participant p1;
  p1.code = "P1";
  Participant p2;
  p2.code = "P2";
  const double b1a[] = {2, 3, 4}, b1u[] = {1, 1, 1}, b2a[] = {1, 2, 3}, b2u[] = {0, 1, 2};
  const double s1a[] = {1, 1, 0}, s1u[] = {0, 0, 0}, s2a[] = {1, 1, 1}, s2u[] = {1, 0, 0};
  for (int k = 0; k < 3; ++k)
    p1.trials.push_back(MakeTrial(1, 1, k + 1, "ocip", b1a[k], s1a[k], 0.3));
  for (int k = 0; k < 3; ++k) p1.trials.push_back(MakeTrial(2, 1, k + 1, "none", b1u[k], s1u[k]));
  for (int k = 0; k < 3; ++k) p2.trials.push_back(MakeTrial(1, 1, k + 1, "none", b2u[k], s2u[k]));
  for (int k = 0; k < 3; ++k)
    p2.trials.push_back(MakeTrial(2, 1, k + 1, "ocip", b2a[k], s2a[k], 0.2));
  data.participants = {p1, p2};
  return data;
}

TEST(ScienceStatistics, SummaryIsTheMeanAndTheSampleStandardDeviation) {
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};  // Σ(v − 5)² = 32
  const Summary s = Summarize(v);
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(32.0 / 7.0), 1e-12);
  EXPECT_TRUE(std::isnan(Summarize(std::vector<double>{3.0}).sd));
  EXPECT_TRUE(std::isnan(Summarize(std::vector<double>{}).mean));
}

TEST(ScienceStatistics, WelchTTestMatchesTheHandComputedStatisticAndTheClosedFormP) {
  // Equal variances (2) and sizes (2): se² = 1 + 1, t = (2 − 5)/√2, Welch df = 2 exactly.
  const TTest t = WelchTTest(std::vector<double>{1, 3}, std::vector<double>{4, 6});
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.t, -3.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(t.df, 2.0, 1e-12);
  EXPECT_NEAR(t.p, PTwoDf(t.t), 1e-9);
  EXPECT_FALSE(WelchTTest(std::vector<double>{1}, std::vector<double>{2, 3}).valid);
  EXPECT_FALSE(WelchTTest(std::vector<double>{1, 1}, std::vector<double>{2, 2}).valid);
}

TEST(ScienceStatistics, PairedTTestMatchesTheHandComputedStatisticAndTheClosedFormP) {
  // d = {2, 1, 3}: mean 2, SD 1, t = 2√3, df 2.
  const TTest t = PairedTTest(std::vector<double>{5, 7, 9}, std::vector<double>{3, 6, 6});
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.t, 2.0 * std::sqrt(3.0), 1e-12);
  EXPECT_DOUBLE_EQ(t.df, 2.0);
  EXPECT_NEAR(t.p, PTwoDf(t.t), 1e-9);
  EXPECT_THROW(PairedTTest(std::vector<double>{1, 2}, std::vector<double>{1}),
               std::invalid_argument);
}

TEST(ScienceStatistics, PearsonMatchesTheHandComputedCorrelationAndItsP) {
  // Sxy = 4, Sxx = Syy = 5: r = 0.8; t = 0.8 √(2/0.36), df 2: p = 0.2 exactly.
  const Correlation c = Pearson(std::vector<double>{1, 2, 3, 4}, std::vector<double>{1, 3, 2, 4});
  ASSERT_TRUE(c.valid);
  EXPECT_EQ(c.n, 4u);
  EXPECT_NEAR(c.r, 0.8, 1e-12);
  EXPECT_NEAR(c.p, 0.2, 1e-9);
  EXPECT_FALSE(Pearson(std::vector<double>{1, 2, 3}, std::vector<double>{5, 5, 5}).valid);
  EXPECT_FALSE(Pearson(std::vector<double>{1, 2}, std::vector<double>{1, 2}).valid);
}

TEST(ScienceReport, MigSetTwoComparesTheTrainingGroupWithTheControlGroupTrialByTrial) {
  const ComparisonTable t = MigGroups(MigStudy(), 2);
  ASSERT_TRUE(t.no_data.empty()) << t.no_data;
  const ComparisonRow& success = t.rows.at(0);
  EXPECT_EQ(success.measure, "Success rate");
  EXPECT_NEAR(success.b.mean, 0.75, 1e-12);  // training rates {1, 0.5}
  EXPECT_NEAR(success.a.mean, 0.25, 1e-12);  // control rates {0, 0.5}
  EXPECT_NEAR(success.b.sd, std::sqrt(0.125), 1e-12);
  const ComparisonRow& balance = t.rows.at(1);
  EXPECT_EQ(balance.measure, "Balance time (s)");
  // training {2, 4, 6, 8}: mean 5, variance 20/3; control {1, 1, 3, 3}: mean 2, variance 4/3.
  EXPECT_EQ(balance.b.n, 4u);
  EXPECT_DOUBLE_EQ(balance.b.mean, 5.0);
  EXPECT_NEAR(balance.b.sd, std::sqrt(20.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(balance.a.mean, 2.0);
  EXPECT_NEAR(balance.a.sd, std::sqrt(4.0 / 3.0), 1e-12);
  ASSERT_TRUE(balance.test.valid);
  EXPECT_NEAR(balance.test.t, 3.0 / std::sqrt(2.0), 1e-12);  // se² = 5/3 + 1/3
  EXPECT_NEAR(balance.test.df, 4.0 / (26.0 / 27.0), 1e-9);   // Welch–Satterthwaite
  EXPECT_DOUBLE_EQ(*balance.paper.mean_b, 2.36);             // the paper's training group
  EXPECT_DOUBLE_EQ(*balance.paper.mean_a, 1.37);
}

TEST(ScienceReport, MigBlocksOfFiveAverageEachGroupsTrialsOfTheBlock) {
  const std::vector<BlockTable> tables = MigBlocks(MigStudy());
  ASSERT_EQ(tables.size(), 4u);
  const BlockTable& balance = tables[0];
  ASSERT_TRUE(balance.no_data.empty());
  ASSERT_EQ(balance.rows.size(), 4u) << "sets 1 and 3, two blocks each";
  const BlockRow& first = balance.rows[0];
  EXPECT_EQ(first.set_number, 1);
  EXPECT_EQ(first.block, 1);
  EXPECT_EQ(first.training.n, 10u);
  EXPECT_DOUBLE_EQ(first.training.mean, 2.0);  // five 1s and five 3s
  EXPECT_NEAR(first.training.sd, std::sqrt(10.0 / 9.0), 1e-12);
  EXPECT_DOUBLE_EQ(first.control.mean, 0.0);
  const BlockRow& second = balance.rows[1];
  EXPECT_EQ(second.block, 2);
  EXPECT_DOUBLE_EQ(second.training.mean, 3.0);  // five 2s and five 4s
  EXPECT_EQ(balance.rows[2].set_number, 3);
}

TEST(ScienceReport, OcipAssistancePairsEachParticipantsAssistedAndUnassistedSessions) {
  const ComparisonTable t = OcipAssistance(OcipStudy());
  ASSERT_TRUE(t.no_data.empty()) << t.no_data;
  const ComparisonRow& success = t.rows.at(0);
  EXPECT_NEAR(success.a.mean, 1.0 / 6.0, 1e-12);  // unassisted rates {0, 1/3}
  EXPECT_NEAR(success.b.mean, 5.0 / 6.0, 1e-12);  // assisted rates {2/3, 1}
  EXPECT_FALSE(success.test.valid) << "both differences are 2/3: no variance";
  EXPECT_DOUBLE_EQ(*success.paper.mean_b, 0.792);
  const ComparisonRow& balance = t.rows.at(1);
  EXPECT_EQ(balance.a.n, 6u);
  EXPECT_DOUBLE_EQ(balance.a.mean, 1.0);
  EXPECT_NEAR(balance.a.sd, std::sqrt(0.4), 1e-12);
  EXPECT_DOUBLE_EQ(balance.b.mean, 2.5);
  EXPECT_NEAR(balance.b.sd, std::sqrt(1.1), 1e-12);
  // d = {1, 2, 3, 1, 1, 1}: mean 1.5, SD √0.7, t = 1.5 / (√0.7/√6), df 5.
  ASSERT_TRUE(balance.test.valid);
  EXPECT_NEAR(balance.test.t, 1.5 / (std::sqrt(0.7) / std::sqrt(6.0)), 1e-12);
  EXPECT_DOUBLE_EQ(balance.test.df, 5.0);
}

TEST(ScienceReport, CorrelationsUseFirstSetPerformanceSyntheticSkillAndTheTrialsOwnMeasures) {
  // Four participants: first set one unassisted trial with balance {1, 2, 3, 4}; one OCIP trial
  // in session 2 with PRA {1, 3, 2, 4} % and balance {4, 3, 2, 1}; skill {0.1 … 0.4}.
  StudyData data;
  const double initial[] = {1, 2, 3, 4}, pra[] = {1, 3, 2, 4}, own[] = {4, 3, 2, 1};
  for (int i = 0; i < 4; ++i) {
    Participant p;
    p.code = "P" + std::to_string(i);
    p.synthetic_skill = 0.1 * (i + 1);
    p.trials.push_back(MakeTrial(1, 1, 1, "none", initial[i], 0.0));
    p.trials.push_back(MakeTrial(2, 1, 1, "ocip", own[i], 1.0, pra[i] / 100.0));
    data.participants.push_back(std::move(p));
  }
  const std::vector<CorrelationTable> initial_tables = InitialSkillCorrelations(data);
  ASSERT_EQ(initial_tables.size(), 1u);
  const CorrelationTable& t = initial_tables[0];
  EXPECT_EQ(t.criterion, "ocip");
  const CorrelationRow& balance = t.rows.at(1);
  EXPECT_EQ(balance.measure, "Balance time (s)");
  ASSERT_TRUE(balance.result.valid);
  EXPECT_NEAR(balance.result.r, 0.8, 1e-12);
  EXPECT_NEAR(balance.result.p, 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(*balance.paper_r, -0.427);
  EXPECT_FALSE(t.rows.at(0).result.valid) << "every first-set success rate is 0";
  const CorrelationRow& skill = t.rows.back();
  EXPECT_EQ(skill.measure, "Synthetic skill");
  EXPECT_NEAR(skill.result.r, 0.8, 1e-12);
  const std::vector<CorrelationTable> current = CurrentPerformanceCorrelations(data);
  ASSERT_EQ(current.size(), 1u);
  EXPECT_NEAR(current[0].rows.at(0).result.r, -0.8, 1e-12);
  EXPECT_DOUBLE_EQ(*current[0].rows.at(0).paper_r, -0.616);
}

TEST(ScienceReport, SaysSoWhereAComparisonHasNoData) {
  const ScienceReport mig = ComputeScienceReport(MigStudy());
  EXPECT_FALSE(mig.ocip_assistance.no_data.empty());
  EXPECT_TRUE(mig.mig_set2.no_data.empty());
  const ScienceReport ocip = ComputeScienceReport(OcipStudy());
  EXPECT_FALSE(ocip.mig_set2.no_data.empty());
  EXPECT_FALSE(ocip.mig_blocks.at(0).no_data.empty());
  const ScienceReport empty = ComputeScienceReport(StudyData{});
  EXPECT_FALSE(empty.pra.no_data.empty());
  EXPECT_FALSE(empty.initial_skill.at(0).no_data.empty());
  EXPECT_FALSE(empty.current_performance.at(0).no_data.empty());
  const std::string text = FormatMarkdown(mig);
  EXPECT_NE(text.find("No data: no participant has both a session assisted by OCIP"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("Not computed"), std::string::npos);
  const CriteriaComparison none = CompareCriteria(StudyData{}, {});
  EXPECT_FALSE(none.no_data.empty());
  const nlohmann::json j = nlohmann::json::parse(FormatJson(empty));
  EXPECT_TRUE(j["ocip_assistance"].contains("no_data"));
}

// ---- a small recorded study ----

// The demo protocol with one 4-s trial per set and short rests.
std::string ShortProtocol(const hsc::test::TempDir& dir) {
  std::ifstream in(std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json");
  nlohmann::json p = nlohmann::json::parse(in);
  for (auto& set : p["sessions"][0]["sets"]) set["trials"] = 1;
  p["timing"]["trial_duration_s"] = 4.0;
  p["timing"]["countdown_s"] = 0.5;
  p["timing"]["rest_between_trials_s"] = 0.5;
  p["timing"]["rest_between_sets_s"] = 0.5;
  const std::string path = (dir / "short.json").string();
  std::ofstream(path) << p.dump(2);
  return path;
}

struct RecordedStudy {
  hsc::test::TempDir dir{"hsc-science"};
  std::string db = (dir / "hsc.db").string();

  RecordedStudy() {
    std::ostringstream out;
    const std::string protocol = ShortProtocol(dir);
    RunInit(db, out);
    AllocationOptions allocation;
    allocation.protocol_path = protocol;
    allocation.seed = 7;
    allocation.size = 2;
    allocation.block_sizes = {2};
    allocation.out_path = (dir / "table.csv").string();
    RunAllocationGenerate(allocation, out);
    StudyCreateOptions study;
    study.db_path = db;
    study.protocol_path = protocol;
    study.allocation_path = allocation.out_path;
    RunStudyCreate(study, out);
    const double skills[] = {0.3, 0.7};
    for (int i = 0; i < 2; ++i) {
      EnrollOptions e;
      e.db_path = db;
      e.code = "S" + std::to_string(i);
      e.sex = "F";
      e.age = 30;
      e.handedness = "right";
      e.consent_version = "demo-consent-1.0";
      e.synthetic_skill = skills[i];
      RunEnroll(e, out);
      SessionRunOptions s;
      s.db_path = db;
      s.code = e.code;
      s.device = "inprocess";
      s.clock = "lockstep";
      s.display = "none";
      s.auto_start = true;
      s.progress = false;
      s.participant_model =
          "synthetic:skill=" + std::to_string(skills[i]) + ",seed=" + std::to_string(11 + i);
      RunSession(s, out);
    }
  }
};

TEST(ScienceCriteria, ReEvaluationReproducesTheLiveDecisionsAndGivesEveryCriterionAPra) {
  RecordedStudy study;
  storage::Database db = OpenStation(study.db, "test");
  const StudyData data = LoadStudyData(db, "");
  ASSERT_EQ(data.participants.size(), 2u);
  int checked = 0;
  int with_actions = 0;
  std::set<std::string> applied;
  for (const Participant& p : data.participants) {
    ASSERT_EQ(p.trials.size(), 3u);
    for (const Trial& t : p.trials) {
      const storage::TrialRecord record = db.GetTrial(t.trial_id);
      const std::vector<storage::SampleRecord> samples = db.LoadSamples(t.trial_id);
      ASSERT_FALSE(samples.empty());
      const core::SharedControlParams params = SharedControlFromJson(record.parameters_json);
      const TrialCriteria c = ReEvaluateCriteria(params, 0.5, samples);
      if (t.set_number == 2) {
        // Set 2 applies MIG (zero) in one group and shadows it in the other.
        ASSERT_TRUE(c.reproduced_live.has_value()) << p.code;
        EXPECT_TRUE(*c.reproduced_live) << p.code << " set 2";
        ++checked;
        applied.insert(t.assistance);
        // The stored PRA is the applied or shadow MIG zero's; the re-evaluation agrees.
        const std::optional<double> stored =
            t.assistance == "mig" ? t.metrics.pra : t.metrics.shadow_pra;
        ASSERT_TRUE(stored.has_value());
        if (c.actions > 0) {
          EXPECT_NEAR(*stored, static_cast<double>(c.rejected[0]) / c.actions, 1e-12);
        }
      } else {
        EXPECT_FALSE(c.reproduced_live.has_value()) << "sets 1 and 3 ran no criterion";
      }
      if (c.actions > 0) ++with_actions;
      for (int k = 0; k < kCriteria; ++k) {
        EXPECT_GE(c.rejected[static_cast<std::size_t>(k)], 0);
        EXPECT_LE(c.rejected[static_cast<std::size_t>(k)], c.actions) << kCriterionNames[k];
      }
    }
  }
  EXPECT_EQ(checked, 2);
  EXPECT_EQ(applied, (std::set<std::string>{"mig", "none"})) << "one participant per group";
  EXPECT_GT(with_actions, 0);
}

TEST(ScienceCriteria, TheCommandWritesTheReportWithEveryCriterionsPraPerSkillBin) {
  RecordedStudy study;
  ScienceOptions options;
  options.db_path = study.db;
  options.out_dir = study.dir / "report";
  options.jobs = 2;
  std::ostringstream out;
  ASSERT_EQ(RunScienceReport(options, out), 0);
  const std::string text = out.str();
  EXPECT_NE(text.find("# Science report"), std::string::npos);
  EXPECT_NE(text.find("No data: no participant has both a session assisted by OCIP"),
            std::string::npos)
      << "a MIG-style study has no OCIP assistance table";
  std::ifstream in(options.out_dir / "science-report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["trials"], 6);
  const nlohmann::json& criteria = j["criteria"];
  EXPECT_EQ(criteria["skill_source"], "synthetic skill");
  EXPECT_EQ(criteria["trials_reevaluated"], 6);
  EXPECT_EQ(criteria["live_checked"], 2);
  EXPECT_EQ(criteria["live_reproduced"], 2);
  ASSERT_EQ(criteria["bins"].size(), 3u) << "two halves and all";
  for (const nlohmann::json& bin : criteria["bins"]) {
    for (const char* name : kCriterionNames) {
      const nlohmann::json& pooled = bin["criteria"][name]["pooled_percent"];
      if (pooled.is_null()) continue;
      EXPECT_GE(pooled.get<double>(), 0.0);
      EXPECT_LE(pooled.get<double>(), 100.0);
    }
  }
  EXPECT_TRUE(std::filesystem::exists(options.out_dir / "science-report.md"));
}

}  // namespace
}  // namespace hsc::app::science
