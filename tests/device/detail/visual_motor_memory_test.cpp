#include "hsc/device/detail/visual_motor_memory.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace hsc::device::detail {
namespace {

core::State StateWithTheta(double theta) {
  core::State x = core::State::Zero();
  x(core::kTheta) = theta;
  return x;
}

TEST(DelayedFrames, PerceivesEachFrameOnceOldestFirstOnlyAfterTheDelay) {
  DelayedFrames frames;
  for (int i = 0; i < 5; ++i) frames.Show(0.01 * i, StateWithTheta(i));
  std::vector<double> seen;
  const auto perceive = [&](const DisplayedFrame& f) { seen.push_back(f.x(core::kTheta)); };
  frames.PerceiveDue(0.015, 0.02, perceive);  // nothing on screen for 20 ms yet
  EXPECT_TRUE(seen.empty());
  frames.PerceiveDue(0.031, 0.02, perceive);  // frames shown at 0 and 0.01
  EXPECT_EQ(seen, (std::vector<double>{0.0, 1.0}));
  frames.PerceiveDue(0.031, 0.02, perceive);  // the same time again: nothing new
  EXPECT_EQ(seen.size(), 2u);
  frames.PerceiveDue(1.0, 0.02, perceive);
  EXPECT_EQ(seen, (std::vector<double>{0.0, 1.0, 2.0, 3.0, 4.0}));
}

TEST(DelayedFrames, FramesOverwrittenBeforeTheyArePerceivedAreLost) {
  DelayedFrames frames;
  const int shown = DelayedFrames::kCapacity + 40;
  for (int i = 0; i < shown; ++i) frames.Show(0.001 * i, StateWithTheta(i));
  std::vector<double> seen;
  frames.PerceiveDue(10.0, 0.0,
                     [&](const DisplayedFrame& f) { seen.push_back(f.x(core::kTheta)); });
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(DelayedFrames::kCapacity));
  EXPECT_EQ(seen.front(), 40.0);  // the newest kCapacity, in order
  EXPECT_EQ(seen.back(), shown - 1.0);
}

TEST(EfferenceCopy, TheIntentionInForceIsTheLatestThatHadBegun) {
  EfferenceCopy copy;
  EXPECT_TRUE(copy.empty());
  EXPECT_EQ(copy.IntentionAt(5.0), 0.0);
  copy.Record(1.0, 2.0);
  copy.Record(2.0, -3.0);
  EXPECT_FALSE(copy.empty());
  EXPECT_EQ(copy.IntentionAt(0.5), 0.0);
  EXPECT_EQ(copy.IntentionAt(1.0), 2.0);
  EXPECT_EQ(copy.IntentionAt(1.99), 2.0);
  EXPECT_EQ(copy.IntentionAt(7.0), -3.0);
}

TEST(EfferenceCopy, OnlyTheNewestIntentionsAreRemembered) {
  EfferenceCopy copy;
  for (int i = 0; i < EfferenceCopy::kCapacity + 10; ++i) copy.Record(i, 1.0 + i);
  EXPECT_EQ(copy.IntentionAt(100.0), EfferenceCopy::kCapacity + 10.0);
  EXPECT_EQ(copy.IntentionAt(20.0), 21.0);
  EXPECT_EQ(copy.IntentionAt(5.0), 0.0);  // older than anything remembered
}

TEST(EfferenceCopy, PredictionFollowsThePiecewiseIntentionsAsAFineIntegrationDoes) {
  core::CartPendulumParams task;
  core::State start = core::State::Zero();
  start(core::kTheta) = 0.3;
  start(core::kThetaDot) = -0.5;
  start(core::kCartVel) = 0.2;
  EfferenceCopy copy;
  copy.Record(0.0, 1.5);
  copy.Record(0.12, -4.0);  // between two of the forward model's steps
  copy.Record(0.27, 0.0);
  const core::State predicted = copy.Predict(task, start, 0.0, 0.33);
  // Independent truth: RK4 with a step of 0.1 ms (0.12 and 0.27 are whole numbers of steps).
  core::State truth = start;
  const int steps = 3300;
  for (int i = 0; i < steps; ++i) {
    const double t = 0.33 * i / steps;
    const double u = t < 0.12 - 1e-9 ? 1.5 : (t < 0.27 - 1e-9 ? -4.0 : 0.0);
    truth = core::Rk4Step(task, truth, u, 0.33 / steps);
  }
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(predicted(k), truth(k), 1e-6) << "state " << k;
  // With nothing predicted the seen state stays as it was.
  EXPECT_EQ(copy.Predict(task, start, 0.2, 0.2), start);
}

}  // namespace
}  // namespace hsc::device::detail
