#include "hsc/app/cli/science_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hsc/app/cli/station.hpp"
#include "science_fixture.hpp"

namespace hsc::app::science {
namespace {

using test::MakeTrial;
using test::RecordedStudy;

TEST(ScienceData, FirstSetIsTheFirstSetOfTheFirstSessionAndMeanOfSkipsMissingValues) {
  Participant p;
  p.trials = {MakeTrial(1, 1, 1, "none", 1.0, 0.0), MakeTrial(1, 1, 2, "none", 3.0, 1.0),
              MakeTrial(1, 1, 3, "none", 5.0, 1.0), MakeTrial(1, 2, 1, "mig", 9.0, 1.0, 0.25),
              MakeTrial(2, 1, 1, "none", 9.0, 1.0)};
  p.trials[2].metrics.reset();  // a complete trial whose metrics were not computed
  const std::vector<const Trial*> first = FirstSet(p);
  ASSERT_EQ(first.size(), 3u);
  EXPECT_EQ(first[0], &p.trials[0]);
  EXPECT_EQ(first[1], &p.trials[1]);
  EXPECT_EQ(first[2], &p.trials[2]);
  EXPECT_DOUBLE_EQ(MeanOf(first, kBalance), 2.0) << "the trial without metrics adds nothing";
  EXPECT_DOUBLE_EQ(MeanOf(first, kSuccess), 0.5);
  EXPECT_DOUBLE_EQ(MeanOf(first, kTimeToSuccess), 28.0);
  EXPECT_DOUBLE_EQ(MeanOf(first, kError), 0.5);
  EXPECT_FALSE(kError.Of(p.trials[2]));
  EXPECT_EQ(kSuccess.Of(p.trials[1]), 1.0);
  EXPECT_TRUE(std::isnan(MeanOf({&p.trials[2]}, kErgodic)));
  EXPECT_FALSE(p.trials[0].pra());
  EXPECT_EQ(p.trials[3].pra(), 0.25);
  EXPECT_FALSE(p.trials[2].pra());
  EXPECT_TRUE(FirstSet(Participant{}).empty());
}

TEST(ScienceData, LoadsEveryParticipantsCompleteTrialsInSessionSetAndTrialOrder) {
  RecordedStudy study;
  storage::Database db = OpenStation(study.db, "test");
  const StudyData data = LoadStudyData(db, "");
  EXPECT_FALSE(data.study_code.empty());
  ASSERT_EQ(data.participants.size(), 2u);
  const double skills[] = {0.3, 0.7};
  for (std::size_t i = 0; i < 2; ++i) {
    const Participant& p = data.participants[i];
    EXPECT_EQ(p.code, "S" + std::to_string(i));
    EXPECT_FALSE(p.group.empty());
    ASSERT_TRUE(p.synthetic_skill.has_value());
    EXPECT_DOUBLE_EQ(*p.synthetic_skill, skills[i]);
    ASSERT_EQ(p.trials.size(), 3u) << "one trial in each of three sets";
    for (std::size_t k = 0; k < 3; ++k) {
      const Trial& t = p.trials[k];
      EXPECT_EQ(t.session_number, 1);
      EXPECT_EQ(t.set_number, static_cast<int>(k) + 1);
      EXPECT_EQ(t.trial_number, 1);
      EXPECT_GT(t.trial_id, 0);
      EXPECT_EQ(db.GetTrial(t.trial_id).status, core::TrialStatus::kComplete);
      EXPECT_TRUE(t.metrics.has_value());
    }
    EXPECT_EQ(p.trials[0].assistance, "none");
  }
}

}  // namespace
}  // namespace hsc::app::science
