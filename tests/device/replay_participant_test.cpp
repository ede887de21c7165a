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
  // Within the 60 N clamp, and float32 values: the precision the device uses and stores.
  for (int i = 0; i < n; ++i) trace.push_back(static_cast<float>(8.0 * rng.Normal()));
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
  replay.ObserveTrialStart();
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
  const int start_tick = 37;  // the trial starts whenever the device says
  replay.ObserveTrialStart();
  for (int k = 0; k < 1100; ++k) {
    const double elapsed = k * 0.001;
    // Brute force: the last row whose (relative) time has come; none past the final interval.
    double expected = 0.0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      if (times[i] - times[0] <= elapsed + 1e-5) expected = forces[i];
    }
    if (elapsed + 1e-5 >= times.back() - times[0] + 1.0 / 60.0) expected = 0.0;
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
  replay.ObserveTrialStart();
  for (int k = 0; k < 200; ++k) {
    EXPECT_EQ(replay.HandleForce(At(k))[0], trace[static_cast<std::size_t>(k)]);
  }
}

TEST(ReplayParticipant, NobodyPushesBeforeATrialAndEachTrialStartsTheTraceAgain) {
  const auto trace = RandomTrace(50, 5);
  ReplayParticipant replay(trace);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(replay.HandleForce(At(k)), (Vec3{0.0, 0.0, 0.0})) << k;
  for (int trial = 0; trial < 2; ++trial) {
    replay.ObserveTrialStart();
    for (int k = 0; k < 30; ++k) {  // a trial shorter than the trace
      EXPECT_EQ(replay.HandleForce(At(100 + k))[0], trace[static_cast<std::size_t>(k)]) << k;
    }
  }
}

TEST(ReplayParticipant, ReadsAnExportedDeviceFileOneRowPerTickDespiteItsFloatTimes) {
  hsc::test::TempDir dir;
  const auto trace = RandomTrace(30000, 6);
  {
    // The export's `_device.csv` of a 30-s trial stored as one chunk: times since the trial
    // start as float32 offsets from the chunk's start (storage/device_chunk_codec), forces as
    // float32.
    std::ofstream out(dir / "sub-P01_ses-1_set-2_trial-1_att-1_device.csv");
    out << "t_s,position_m,velocity_m_s,acceleration_m_s2,force_n,u_user_m_s2,flags\r\n";
    for (std::size_t i = 0; i < trace.size(); ++i) {
      const double t_s = static_cast<float>(static_cast<double>(i) * 0.001);
      char line[128];
      std::snprintf(line, sizeof line, "%.17g,0,0,0,%.17g,0,16777216\r\n", t_s, trace[i]);
      out << line;
    }
  }
  ReplayParticipant replay =
      ReplayParticipant::FromCsv(dir / "sub-P01_ses-1_set-2_trial-1_att-1_device.csv");
  ASSERT_EQ(replay.size(), trace.size());
  replay.ObserveTrialStart();
  HandleState handle;
  handle.time_s = 12.345;  // the trial starts late in the session
  for (std::size_t k = 0; k < trace.size(); ++k) {
    ASSERT_EQ(replay.HandleForce(handle)[0], trace[k]) << "tick " << k;
    handle.time_s += 0.001;
  }
  EXPECT_EQ(replay.HandleForce(handle)[0], 0.0) << "past the end";
}

TEST(ReplayParticipant, PushesTheRecordedTraceThroughTheDeviceExactlyWithoutSensorNoise) {
  const auto trace = RandomTrace(400, 4);
  SimulatedArmParams params;
  params.force_noise_n = 0.5;  // a recording already holds its arm's noise: none is added
  SimulatedArm arm(params, std::make_unique<ReplayParticipant>(trace));
  test::Rig rig(test::LockstepConfig(), &arm, &arm);
  rig.Control(ControlKind::kEnable);
  for (const DeviceSample& idle : rig.Run(100, FilterMode::kIdle)) {
    EXPECT_EQ(idle.force_n[0], 0.0) << "nobody pushes before the trial";
  }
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
