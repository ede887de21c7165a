#include "hsc/app/cli/science_criteria.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hsc/app/cli/station.hpp"
#include "hsc/app/session/trial_parameters.hpp"
#include "science_fixture.hpp"

namespace hsc::app::science {
namespace {

using test::RecordedStudy;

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
        const std::optional<double> stored = t.assistance == "mig" ? t.pra() : t.shadow_pra();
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

// The trials are read on one thread and re-evaluated on others, each result in its own slot: one
// thread or three (more than the queue holds: six trials, four a worker) give the same numbers,
// and the progress counts up to every trial.
TEST(ScienceCriteria, TheComparisonIsTheSameWhateverTheJobsAndCountsEveryTrial) {
  RecordedStudy study;
  storage::Database db = OpenStation(study.db, "test");
  const StudyData data = LoadStudyData(db, "");
  std::ostringstream progress_one;
  std::ostringstream progress_three;
  const CriteriaComparison one = CompareCriteriaOnDatabase(db, data, 1, &progress_one);
  const CriteriaComparison three = CompareCriteriaOnDatabase(db, data, 3, &progress_three);
  EXPECT_EQ(one.trials_reevaluated, 6);
  EXPECT_EQ(three.trials_reevaluated, 6);
  EXPECT_EQ(one.live_checked, three.live_checked);
  EXPECT_EQ(one.live_reproduced, three.live_reproduced);
  ASSERT_EQ(one.bins.size(), three.bins.size());
  for (std::size_t b = 0; b < one.bins.size(); ++b) {
    EXPECT_EQ(one.bins[b].trials, three.bins[b].trials);
    for (std::size_t c = 0; c < kCriteria; ++c) {
      // The same bits (a bin without actions has NaN in both).
      const auto same = [](double a, double b) {
        return a == b || (std::isnan(a) && std::isnan(b));
      };
      EXPECT_TRUE(same(one.bins[b].pooled_percent[c], three.bins[b].pooled_percent[c])) << b << c;
      EXPECT_TRUE(same(one.bins[b].pra_percent[c].mean, three.bins[b].pra_percent[c].mean))
          << b << c;
    }
  }
  for (const std::ostringstream* progress : {&progress_one, &progress_three}) {
    const std::string text = progress->str();
    EXPECT_NE(text.find("re-evaluated 6 of 6 trials\n"), std::string::npos) << text;
  }
}

// A trial that cannot be read stops the comparison with the storage's own error: the threads
// re-evaluating the trials read before it end, and nothing waits for them forever.
TEST(ScienceCriteria, ATrialThatCannotBeReadStopsTheComparisonWithItsError) {
  RecordedStudy study;
  storage::Database db = OpenStation(study.db, "test");
  StudyData data = LoadStudyData(db, "");
  ASSERT_EQ(data.participants.size(), 2u);
  data.participants[1].trials[1].trial_id = 987654;
  for (const int jobs : {1, 2}) {
    EXPECT_THROW(CompareCriteriaOnDatabase(db, data, jobs, nullptr), std::exception) << jobs;
  }
}

}  // namespace
}  // namespace hsc::app::science
