#include "hsc/device/synthetic_population.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "population_measure.hpp"

namespace hsc::device {
namespace {

TEST(SyntheticPopulation, SkillsAreReproducibleFromSeedAndIndexAlone) {
  const PopulationParams params;
  EXPECT_EQ(DrawSkill(params, 7, 3), DrawSkill(params, 7, 3));
  EXPECT_NE(DrawSkill(params, 7, 3), DrawSkill(params, 7, 4));
  EXPECT_NE(DrawSkill(params, 7, 3), DrawSkill(params, 8, 3));
  EXPECT_NE(ParticipantModelSeed(7, 3), ParticipantModelSeed(7, 4));
  EXPECT_NE(DeriveSeed(1, 2, 3), DeriveSeed(1, 3, 2));
}

TEST(SyntheticPopulation, SkillsFollowTheTruncatedNormal) {
  PopulationParams params;  // symmetric truncation at ±3 σ, so the moments barely change
  params.skill_mean = 0.5;
  params.skill_sd = 0.1;
  params.skill_min = 0.2;
  params.skill_max = 0.8;
  std::vector<double> skills;
  for (std::uint64_t i = 0; i < 4000; ++i) skills.push_back(DrawSkill(params, 11, i));
  double mean = 0.0;
  for (const double s : skills) mean += s / static_cast<double>(skills.size());
  double var = 0.0;
  for (const double s : skills) var += (s - mean) * (s - mean) / static_cast<double>(skills.size());
  EXPECT_GE(*std::min_element(skills.begin(), skills.end()), params.skill_min);
  EXPECT_LE(*std::max_element(skills.begin(), skills.end()), params.skill_max);
  // 4000 draws: SE of the mean ≈ 0.0016.
  EXPECT_NEAR(mean, params.skill_mean, 0.01);
  EXPECT_NEAR(std::sqrt(var), params.skill_sd, 0.01);
  // The default population stays inside its bounds too.
  const PopulationParams defaults;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    const double skill = DrawSkill(defaults, 3, i);
    ASSERT_GE(skill, defaults.skill_min);
    ASSERT_LE(skill, defaults.skill_max);
  }
}

TEST(SyntheticPopulation, BadParametersAreRefusedByName) {
  PopulationParams params;
  params.skill_sd = -0.1;
  EXPECT_THROW(Validate(params), std::invalid_argument);
  params = {};
  params.skill_min = 0.6;
  params.skill_max = 0.4;
  EXPECT_THROW(Validate(params), std::invalid_argument);
  params = {};
  params.skill_mean = 0.99;
  try {
    Validate(params);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("skill_mean"), std::string::npos);
  }
}

// The shipped MIG study's task, timing and success region.
test::ProtocolSetup MigSetup() {
  return test::SetupFromProtocol(std::string(HSC_ASSETS_DIR) + "/protocols/mig-study.json");
}

TEST(SyntheticPopulation, OutcomesRiseWithSkill) {
  const test::ProtocolSetup setup = MigSetup();
  std::vector<test::Measured> at;
  for (const double skill : {0.2, 0.5, 0.8}) {
    test::Measured sum;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      test::MeasureParticipant(setup, skill, seed, 6, &sum);
    }
    at.push_back(test::Mean(sum));
  }
  EXPECT_LT(at[0].success_rate, at[1].success_rate);
  EXPECT_LT(at[1].success_rate, at[2].success_rate);
  EXPECT_LT(at[0].balance_time_s, at[1].balance_time_s);
  EXPECT_LT(at[1].balance_time_s, at[2].balance_time_s);
}

TEST(SyntheticPopulation, ASmallDefaultPopulationLandsNearThePapersUnassistedColumn) {
  // The paper (n = 40, unassisted): success rate 0.348, balance time 0.191 s, time to success
  // 25.3 s. A small population with fixed seeds; the bounds are wider than the calibration
  // targets (README: 0.35 ± 0.10, ≤ 0.6 s, 25 ± 3 s) for its sampling error.
  const test::ProtocolSetup setup = MigSetup();
  const PopulationParams params;
  test::Measured sum;
  for (std::uint64_t i = 0; i < 10; ++i) {
    test::MeasureParticipant(setup, DrawSkill(params, 1, i), ParticipantModelSeed(1, i), 4, &sum);
  }
  const test::Measured m = test::Mean(sum);
  EXPECT_GE(m.success_rate, 0.15);
  EXPECT_LE(m.success_rate, 0.55);
  EXPECT_LE(m.balance_time_s, 0.8);
  EXPECT_GE(m.time_to_success_s, 20.0);
  EXPECT_LE(m.time_to_success_s, 29.5);
}

}  // namespace
}  // namespace hsc::device
