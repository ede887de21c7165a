#include "hsc/device/replay_participant.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "device_test_rig.hpp"
#include "hsc/device/rng.hpp"
#include "hsc/device/simulated_arm.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::device {
namespace {

std::vector<double> RandomTrace(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> trace;
  for (int i = 0; i < n; ++i) trace.push_back(8.0 * rng.Normal());  // within the 60 N clamp
  return trace;
}

HandleState At(int tick) {
  HandleState handle;
  handle.time_s = tick * 0.001;
  return handle;
}

TEST(ReplayParticipant, ReproducesAPerTickTraceExactlyThenStops) {
  const auto trace = RandomTrace(500, 1);
  ReplayParticipant replay(trace);
  for (int k = 0; k < 500; ++k) {
    EXPECT_EQ(replay.HandleForce(At(k)), (Vec3{trace[static_cast<std::size_t>(k)], 0.0, 0.0}));
  }
  EXPECT_EQ(replay.HandleForce(At(500)), (Vec3{0.0, 0.0, 0.0}));
}

TEST(ReplayParticipant, HoldsEachTimedRowUntilTheNext) {
  std::vector<double> times;
  for (int i = 0; i < 60; ++i) times.push_back(10.0 + i / 60.0);  // a trial's t_s rows
  const auto forces = RandomTrace(60, 2);
  ReplayParticipant replay(times, forces);
  const int start_tick = 37;  // replay starts whenever the device is
  for (int k = 0; k < 1100; ++k) {
    const double elapsed = k * 0.001;
    // Brute force: the last row whose (relative) time has come; none past the final interval.
    double expected = 0.0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      if (times[i] - times[0] <= elapsed + 1e-9) expected = forces[i];
    }
    if (elapsed + 1e-9 >= times.back() - times[0] + 1.0 / 60.0) expected = 0.0;
    EXPECT_EQ(replay.HandleForce(At(start_tick + k))[0], expected) << k;
  }
}

TEST(ReplayParticipant, LoadsTheForceColumnOfAnExportedTrialExactly) {
  hsc::test::TempDir dir;
  const auto trace = RandomTrace(200, 3);
  {
    std::ofstream out(dir / "trial.csv");
    out << "tick,theta_rad,force_x_n,u_user_mps2\n";
    for (std::size_t i = 0; i < trace.size(); ++i) {
      char line[128];
      std::snprintf(line, sizeof line, "%zu,0.5,%.17g,1.0\n", i, trace[i]);
      out << line;
    }
  }
  ReplayParticipant replay = ReplayParticipant::FromCsv(dir / "trial.csv");
  ASSERT_EQ(replay.size(), trace.size());
  for (int k = 0; k < 200; ++k) {
    EXPECT_EQ(replay.HandleForce(At(k))[0], trace[static_cast<std::size_t>(k)]);
  }
}

TEST(ReplayParticipant, PushesTheRecordedTraceThroughTheDeviceExactly) {
  const auto trace = RandomTrace(400, 4);
  SimulatedArmParams params;
  params.force_noise_n = 0.0;
  SimulatedArm arm(params, std::make_unique<ReplayParticipant>(trace));
  test::Rig rig(test::LockstepConfig(), &arm, &arm);
  rig.Control(ControlKind::kEnable);
  const auto samples = rig.Run(400);
  ASSERT_EQ(samples.size(), 400u);
  for (std::size_t i = 0; i < samples.size(); ++i) EXPECT_EQ(samples[i].force_n[0], trace[i]);
}

TEST(ReplayParticipant, BadFilesAreRefusedNamingFileLineAndValue) {
  hsc::test::TempDir dir;
  auto message = [](const std::filesystem::path& path) {
    try {
      ReplayParticipant::FromCsv(path);
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_NE(message(dir / "missing.csv").find("missing.csv"), std::string::npos);
  { std::ofstream(dir / "nocol.csv") << "time_s,theta_rad\n0,1\n"; }
  EXPECT_NE(message(dir / "nocol.csv").find("no force column"), std::string::npos);
  { std::ofstream(dir / "bad.csv") << "time_s,force_x_n\n0,1\n0.01,abc\n"; }
  const std::string bad = message(dir / "bad.csv");
  EXPECT_NE(bad.find("line 3"), std::string::npos) << bad;
  EXPECT_NE(bad.find("abc"), std::string::npos) << bad;
  { std::ofstream(dir / "order.csv") << "time_s,force_x_n\n0,1\n0,2\n"; }
  EXPECT_NE(message(dir / "order.csv").find("increasing"), std::string::npos);
}

}  // namespace
}  // namespace hsc::device
