#include "hsc/device/simulated_arm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "hsc/device/rng.hpp"

namespace hsc::device {
namespace {

class ConstantPush final : public Participant {
 public:
  explicit ConstantPush(double force_n) : force_n_(force_n) {}
  void ObserveTaskState(const core::TaskState& state) override { seen_theta = state.x(0); }
  Vec3 HandleForce(const HandleState&) override { return {force_n_, 0.0, 0.0}; }
  double seen_theta = 0.0;

 private:
  double force_n_;
};

TEST(SimulatedArm, VelocityTracksTheCommandAsAFirstOrderLag) {
  SimulatedArmParams params;
  params.force_noise_n = 0.0;
  SimulatedArm arm(params);
  const double tau = params.velocity_time_constant_s;
  const double dt = params.period_s;
  for (int k = 1; k <= 50; ++k) {
    ArmReading reading;
    arm.Read(&reading);
    arm.CommandVelocity({0.2, 0.0, -0.1});
    const double t = k * dt;
    EXPECT_NEAR(arm.velocity_mps()[0], 0.2 * (1.0 - std::exp(-t / tau)), 1e-12);
    EXPECT_NEAR(arm.position_m()[0], 0.2 * (t - tau * (1.0 - std::exp(-t / tau))), 1e-12);
    EXPECT_NEAR(arm.velocity_mps()[2], -0.1 * (1.0 - std::exp(-t / tau)), 1e-12);
  }
}

TEST(SimulatedArm, SensorNoiseIsSeededWithTheGivenSpread) {
  SimulatedArmParams params;
  params.force_noise_n = 0.5;
  params.seed = 9;
  SimulatedArm a(params, std::make_unique<ConstantPush>(3.0));
  SimulatedArm b(params, std::make_unique<ConstantPush>(3.0));
  double sum = 0.0;
  double sum2 = 0.0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    ArmReading ra;
    ArmReading rb;
    a.Read(&ra);
    b.Read(&rb);
    ASSERT_EQ(ra.force_n, rb.force_n);
    const double e = ra.force_n[0] - 3.0;
    sum += e;
    sum2 += e * e;
    a.CommandVelocity({});
    b.CommandVelocity({});
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum2 / kN), 0.5, 0.02);
}

// Without encoder noise (the default) the readings are the bits p + σ_f·n_f and p + 0·n_p of a
// generator that draws every normal, the three forces' and then the three encoders', whatever
// the arm skips (a skipped normal may be the first or the second of its pair). The
// second axis starts at −0, the one position whose sum's sign follows the normal's (an arm's
// first reading; the first velocity step makes it +0).
TEST(SimulatedArm, ReadingsWithoutEncoderNoiseAreTheDrawsOfEveryNormal) {
  int negative_zeros = 0;
  for (std::uint64_t seed = 1; seed <= 64; ++seed) {
    SimulatedArmParams params;
    params.force_noise_n = 0.5;
    params.position_noise_m = 0.0;
    params.seed = seed;
    params.start_position_m = {0.1, -0.0, 0.0};
    SimulatedArm arm(params, std::make_unique<ConstantPush>(3.0));
    Rng reference(seed);
    for (int k = 0; k < 50; ++k) {
      ArmReading reading;
      arm.Read(&reading);
      double force_noise[3];
      for (double& n : force_noise) n = reference.Normal();
      for (int i = 0; i < 3; ++i) {
        const double push = i == 0 ? 3.0 : 0.0;
        const double force = push + 0.0 + params.force_noise_n * force_noise[i];
        ASSERT_EQ(reading.force_n[i], force) << "seed " << seed << " tick " << k << " axis " << i;
      }
      for (int i = 0; i < 3; ++i) {
        const double position = arm.position_m()[i] + 0.0 * reference.Normal();
        ASSERT_EQ(reading.position_m[i], position)
            << "seed " << seed << " tick " << k << " axis " << i;
        ASSERT_EQ(std::signbit(reading.position_m[i]), std::signbit(position))
            << "seed " << seed << " tick " << k << " axis " << i;
        negative_zeros += reading.position_m[i] == 0.0 && std::signbit(reading.position_m[i]);
      }
      arm.CommandVelocity({0.05, 0.0, 0.0});
    }
  }
  EXPECT_GT(negative_zeros, 0) << "no −0 reading: the −0 start was not exercised";
}

TEST(SimulatedArm, ReplacedParticipantPushesFromTheNextRead) {
  SimulatedArmParams params;
  params.force_noise_n = 0.0;
  SimulatedArm arm(params, std::make_unique<ConstantPush>(1.0));
  ArmReading reading;
  arm.Read(&reading);
  EXPECT_EQ(reading.force_n[0], 1.0);
  auto second = std::make_unique<ConstantPush>(2.0);
  ConstantPush* second_ptr = second.get();
  arm.ReplaceParticipant(std::move(second));
  arm.ReplaceParticipant(std::make_unique<ConstantPush>(4.0));  // supersedes the 2 N one
  arm.Read(&reading);
  EXPECT_EQ(reading.force_n[0], 4.0);
  (void)second_ptr;
  arm.ReplaceParticipant(nullptr);  // nobody
  arm.Read(&reading);
  EXPECT_EQ(reading.force_n[0], 0.0);
  arm.SetExternalForce({0.0, 5.0, 0.0});
  arm.Read(&reading);
  EXPECT_EQ(reading.force_n[1], 5.0);
}

TEST(SimulatedArm, TaskStateReachesTheParticipant) {
  SimulatedArmParams params;
  auto push = std::make_unique<ConstantPush>(0.0);
  ConstantPush* seen = push.get();
  SimulatedArm arm(params, std::move(push));
  core::TaskState state;
  state.x(0) = 1.25;
  arm.ObserveTaskState(state);
  EXPECT_EQ(seen->seen_theta, 1.25);
}

TEST(SimulatedArm, BadParametersAreRefused) {
  SimulatedArmParams params;
  params.velocity_time_constant_s = 0.0;
  EXPECT_THROW(SimulatedArm{params}, std::invalid_argument);
  params = SimulatedArmParams{};
  params.force_noise_n = -1.0;
  EXPECT_THROW(SimulatedArm{params}, std::invalid_argument);
}

/// Replays a recorded sensor reading.
class RecordedReading final : public Participant {
 public:
  void ObserveTaskState(const core::TaskState&) override {}
  Vec3 HandleForce(const HandleState&) override { return {2.5, -1.0, 0.25}; }
  bool IsSensorRecording() const override { return true; }
};

TEST(SimulatedArm, ARecordedSensorReadingIsReadBackWithoutNoiseAPushWithIt) {
  SimulatedArmParams params;
  params.force_noise_n = 0.5;
  SimulatedArm recorded(params, std::make_unique<RecordedReading>());
  SimulatedArm pushed(params, std::make_unique<ConstantPush>(2.5));
  for (int i = 0; i < 100; ++i) {
    ArmReading reading;
    recorded.Read(&reading);
    ASSERT_EQ(reading.force_n, (Vec3{2.5, -1.0, 0.25})) << i;
    recorded.CommandVelocity({});
  }
  ArmReading reading;
  pushed.Read(&reading);
  EXPECT_NE(reading.force_n[0], 2.5) << "a model's push gets the sensor's noise";
}
}  // namespace
}  // namespace hsc::device
