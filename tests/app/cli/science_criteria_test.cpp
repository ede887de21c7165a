#include "hsc/app/cli/science_criteria.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <set>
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

}  // namespace
}  // namespace hsc::app::science
