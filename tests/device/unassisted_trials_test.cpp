#include "hsc/device/unassisted_trials.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "hsc/device/participant_spec.hpp"
#include "hsc/device/synthetic_participant.hpp"

namespace hsc::device {
namespace {

/// Pushes a constant force (N) while a trial runs (the display's trial clock is past 0), so
/// the sensor is zeroed with a relaxed hand.
class SteadyPusher final : public Participant {
 public:
  explicit SteadyPusher(double force_n) : force_n_(force_n) {}
  void ObserveTaskState(const core::TaskState& state) override {
    ++frames;
    last_seen = state;
  }
  Vec3 HandleForce(const HandleState&) override {
    return {last_seen.trial_time_s > 0.0 ? force_n_ : 0.0, 0.0, 0.0};
  }
  int frames = 0;
  core::TaskState last_seen;

 private:
  double force_n_;
};

UnassistedTrialsOptions ShortTrials() {
  UnassistedTrialsOptions options;
  options.trial_s = 2.0;
  options.countdown_s = 0.5;
  options.rest_s = 0.5;
  return options;
}

TEST(UnassistedTrials, NobodyPushingLeavesThePendulumHangingForTheWholeTrial) {
  UnassistedTrials trials(ShortTrials(), std::make_unique<NoParticipant>());
  const auto& samples = trials.RunTrial();
  ASSERT_EQ(samples.size(), 120u);  // 2 s at 60 Hz
  for (const core::MetricSample& s : samples) {
    // Sensor noise only (σ 0.05 N, zeroed sensor): u_user σ = k_cart · 0.05 N / M = 0.1 m/s².
    EXPECT_NEAR(std::abs(s.x[core::kTheta]), 3.141592653589793, 0.02);
    EXPECT_NEAR(s.u_user, 0.0, 0.6);
  }
}

TEST(UnassistedTrials, APushMovesTheCartAndSwingsThePendulumAsTheModelSays) {
  auto person = std::make_unique<SteadyPusher>(2.0);
  SteadyPusher* seen = person.get();
  UnassistedTrials trials(ShortTrials(), std::move(person));
  const auto& samples = trials.RunTrial();
  ASSERT_FALSE(samples.empty());
  // A steady push accelerates the cart to the right; hanging down, the bob lags behind it
  // (paper coupling: θ̈ = … + u cos θ with cos π = −1, so θ moves away from π).
  EXPECT_GT(samples.back().x[core::kCartPos], 0.0);
  EXPECT_GT(samples.back().u_user, 0.0);
  double swing = 0.0;
  for (const core::MetricSample& s : samples) {
    swing = std::max(swing, std::abs(core::WrapAngle(s.x[core::kTheta] - 3.141592653589793)));
  }
  EXPECT_GT(swing, 0.01);
  // The participant was shown every filter period (rest, countdown and trial), and what it
  // saw last is the state one period before the trial's end.
  EXPECT_GE(seen->frames, 180);
  EXPECT_NEAR(seen->last_seen.trial_time_s, 2.0 - 1.0 / 60.0, 1e-9);
}

TEST(UnassistedTrials, TrialsRepeatFromTheStartPositionAndAreReproducible) {
  const auto run = [] {
    UnassistedTrials trials(ShortTrials(),
                            std::make_unique<SyntheticParticipant>(
                                ParticipantContextFor(ShortTrials().config), 0.6, 5));
    std::vector<core::MetricSample> both = trials.RunTrial();
    const auto& second = trials.RunTrial();
    EXPECT_NEAR(std::abs(second.front().x[core::kTheta]), 3.141592653589793, 0.05);
    both.insert(both.end(), second.begin(), second.end());
    return both;
  };
  const auto a = run();
  const auto b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].x, b[i].x) << "sample " << i;
    ASSERT_EQ(a[i].u_user, b[i].u_user);
  }
}

TEST(UnassistedTrials, BadTimingsAreRefused) {
  UnassistedTrialsOptions options;
  options.trial_s = 0.0;
  EXPECT_THROW(UnassistedTrials(options, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::device
