#include "hsc/app/cli/science_comparisons.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "science_fixture.hpp"

namespace hsc::app::science {
namespace {

using test::MakeTrial;
using test::MigStudy;
using test::OcipStudy;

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

// The paper's correlations are of OCIP: another criterion's table has no paper figures beside it.
TEST(ScienceReport, OnlyTheOcipCorrelationsHaveThePapersFiguresBesideThem) {
  StudyData data;
  const double initial[] = {1, 2, 3, 4}, pra[] = {1, 3, 2, 4}, own[] = {4, 3, 2, 1};
  for (int i = 0; i < 4; ++i) {
    Participant p;
    p.code = "P" + std::to_string(i);
    p.trials.push_back(MakeTrial(1, 1, 1, "none", initial[i], 0.0));
    p.trials.push_back(MakeTrial(2, 1, 1, "mig", own[i], 1.0, pra[i] / 100.0));
    data.participants.push_back(std::move(p));
  }
  for (const std::vector<CorrelationTable>& tables :
       {InitialSkillCorrelations(data), CurrentPerformanceCorrelations(data)}) {
    ASSERT_EQ(tables.size(), 1u);
    EXPECT_EQ(tables[0].criterion, "mig");
    ASSERT_FALSE(tables[0].rows.empty());
    for (const CorrelationRow& row : tables[0].rows) {
      EXPECT_FALSE(row.paper_r) << row.measure;
      EXPECT_TRUE(row.paper_p.empty()) << row.measure;
    }
  }
  EXPECT_NEAR(CurrentPerformanceCorrelations(data)[0].rows.at(0).result.r, -0.8, 1e-12);
}

TEST(ScienceReport, WithoutAnAssistedTrialEachCorrelationIsOneTableSayingSo) {
  StudyData data;
  Participant p;
  p.code = "P0";
  p.trials.push_back(MakeTrial(1, 1, 1, "none", 1.0, 0.0));
  data.participants.push_back(std::move(p));
  const std::vector<CorrelationTable> initial = InitialSkillCorrelations(data);
  ASSERT_EQ(initial.size(), 1u);
  EXPECT_EQ(initial[0].title, "PRA against initial skill");
  EXPECT_EQ(initial[0].no_data, "no assisted trial with a PRA");
  EXPECT_TRUE(initial[0].rows.empty());
  const std::vector<CorrelationTable> current = CurrentPerformanceCorrelations(data);
  ASSERT_EQ(current.size(), 1u);
  EXPECT_EQ(current[0].title, "PRA against the trial's own performance");
  EXPECT_EQ(current[0].no_data, "no assisted trial with a PRA");
  EXPECT_TRUE(current[0].rows.empty());
}

TEST(ScienceReport, MigSetThreeComparesThePostTrainingSetPooledAndPerParticipant) {
  const ComparisonTable t = MigGroups(MigStudy(), 3);
  ASSERT_TRUE(t.no_data.empty()) << t.no_data;
  const ComparisonRow& balance = t.rows.at(1);
  EXPECT_DOUBLE_EQ(balance.b.mean, 2.5);  // T1 five 1s, five 2s; T2 five 3s, five 4s
  EXPECT_DOUBLE_EQ(balance.a.mean, 0.0);
  EXPECT_FALSE(balance.paper.t) << "the paper has no t test of set 3";
  ASSERT_TRUE(balance.participant_means);
  EXPECT_EQ(balance.participant_means->b.n, 2u);
  EXPECT_DOUBLE_EQ(balance.participant_means->b.mean, 2.5);  // {1.5, 3.5}
  EXPECT_NEAR(balance.participant_means->b.sd, std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(t.rows.at(0).participant_means) << "success rate is per participant already";
}

// Trained T1, T2 (OCIP, then unassisted), control K1, K2 (unassisted twice), non-training N1
// (unassisted, then OCIP: no part in it). Second-session balance: T1 {1, 3}, T2 {2, 4}, K1
// {2, 6}, K2 {4, 4}.
StudyData RetentionStudy() {
  StudyData data;
  const struct {
    const char* code;
    const char* first;
    const char* second;
    double balance[2];
  } people[] = {{"T1", "ocip", "none", {1, 3}},
                {"K1", "none", "none", {2, 6}},
                {"N1", "none", "ocip", {9, 9}},
                {"T2", "ocip", "none", {2, 4}},
                {"K2", "none", "none", {4, 4}}};
  for (const auto& who : people) {
    Participant p;
    p.code = who.code;
    for (int k = 1; k <= 2; ++k) p.trials.push_back(MakeTrial(1, 1, k, who.first, 8.0, 1.0));
    for (int k = 1; k <= 2; ++k) {
      p.trials.push_back(MakeTrial(2, 1, k, who.second, who.balance[k - 1], k == 1 ? 1.0 : 0.0));
    }
    data.participants.push_back(std::move(p));
  }
  return data;
}

TEST(ScienceReport, OcipRetentionComparesTheSecondSessionsWithStudentsT) {
  const ComparisonTable t = OcipRetention(RetentionStudy());
  ASSERT_TRUE(t.no_data.empty()) << t.no_data;
  const ComparisonRow& balance = t.rows.at(1);
  // Trained {1, 3, 2, 4}: mean 2.5, variance 5/3; control {2, 6, 4, 4}: mean 4, variance 8/3;
  // pooled 13/6, se = √(13/6 · (1/4 + 1/4)), df 6.
  EXPECT_DOUBLE_EQ(balance.b.mean, 2.5);
  EXPECT_DOUBLE_EQ(balance.a.mean, 4.0);
  ASSERT_TRUE(balance.test.valid);
  EXPECT_NEAR(balance.test.t, -1.5 / std::sqrt(13.0 / 12.0), 1e-12);
  EXPECT_DOUBLE_EQ(balance.test.df, 6.0);
  // Per participant: trained {2, 3}, control {4, 4}: pooled variance 1/4, t = −1.5 / 0.5, df 2.
  ASSERT_TRUE(balance.participant_means);
  ASSERT_TRUE(balance.participant_means->test.valid);
  EXPECT_NEAR(balance.participant_means->test.t, -3.0, 1e-12);
  EXPECT_DOUBLE_EQ(balance.participant_means->test.df, 2.0);
  EXPECT_DOUBLE_EQ(*t.rows.at(3).paper.mean_b, 0.621);  // the paper's trained RMS error
  EXPECT_DOUBLE_EQ(*t.rows.at(3).paper.t, -1.963);
  EXPECT_DOUBLE_EQ(t.rows.at(0).b.mean, 0.5) << "success rates per participant";
}

TEST(ScienceReport, OcipRetentionSaysSoWithoutTrainedOrControlParticipants) {
  EXPECT_FALSE(OcipRetention(MigStudy()).no_data.empty());
  EXPECT_FALSE(OcipAnova(MigStudy()).at(0).no_data.empty());
}

// The ANOVA's data are each participant's block means; a participant with an incomplete block
// is left out and named, and the rest is the analysis of those means.
TEST(ScienceReport, MigAnovaAnalysesBlockMeansAndLeavesOutAnIncompleteParticipant) {
  StudyData data = MigStudy();
  for (Trial& t : data.participants[1].trials) {  // T2: set 3 trial 1 from 3 to 7
    if (t.set_number == 3 && t.trial_number == 1) t.metrics->balance_time_s = 7.0;
  }
  std::vector<Trial>& c2 = data.participants[3].trials;  // C2 without set 3 trial 2
  c2.erase(std::remove_if(c2.begin(), c2.end(),
                          [](const Trial& t) { return t.set_number == 3 && t.trial_number == 2; }),
           c2.end());
  const std::vector<AnovaTable> tables = MigAnova(data);
  ASSERT_EQ(tables.size(), 4u);
  const AnovaTable& balance = tables[0];
  ASSERT_TRUE(balance.no_data.empty()) << balance.no_data;
  EXPECT_EQ(balance.levels.size(), 4u) << "two blocks in each of sets 1 and 3";
  EXPECT_EQ(balance.training, 2u);
  EXPECT_EQ(balance.control, 1u);
  ASSERT_EQ(balance.dropped.size(), 1u);
  EXPECT_EQ(balance.dropped[0], "C2: set 3 block 1 has 4 of 5 trials with the measure");
  const MixedAnova expected =
      FitMixedAnova({{1, 2, 1, 2}, {3, 4, 3.8, 4}, {0, 0, 0, 0}}, {1, 1, 0}, 2);
  ASSERT_TRUE(expected.valid);
  EXPECT_NEAR(balance.result.block.f, expected.block.f, 1e-12);
  EXPECT_NEAR(balance.result.interaction.f, expected.interaction.f, 1e-12);
  EXPECT_NEAR(balance.result.group.f, expected.group.f, 1e-12);
  EXPECT_EQ(balance.result.group.df2, 1.0);
  EXPECT_EQ(balance.result.block.df1, 3.0);
  EXPECT_DOUBLE_EQ(*balance.paper_block.f, 10.775);
  EXPECT_EQ(balance.paper_group.p_text, ">0.05");
}

}  // namespace
}  // namespace hsc::app::science
