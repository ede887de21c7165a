// Draw times of the participant frame (budget ≤ 2 ms at 1280×720) and the operator console,
// and the sustained frame rate while writing replay video.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hsc/tests/support/allocation_counter.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/ui/frame_pacer.hpp"
#include "hsc/ui/offscreen_sinks.hpp"
#include "hsc/ui/operator_console.hpp"
#include "hsc/ui/participant_display.hpp"
#include "hsc/ui/replay_video.hpp"

namespace {

using namespace hsc::ui;

ParticipantScreen MovingScreen(int i) {
  ParticipantScreen s;
  s.task.trial_time_s = i / 60.0;
  s.task.x = hsc::core::State(std::sin(0.01 * i) * 3.0, 0.0, 4.0 * std::sin(0.003 * i), 0.0);
  return s;
}

void BM_ParticipantTrialFrame1280x720(benchmark::State& state) {
  const ParticipantDisplay display(DisplayConfig{});
  Image frame = display.MakeFrame();
  int i = 0;
  const hsc::test::ScopedAllocationCounter counter;
  for (auto _ : state) {
    display.Draw(MovingScreen(i++), &frame);
    benchmark::DoNotOptimize(frame.data());
  }
  state.counters["allocs_per_frame"] =
      static_cast<double>(counter.allocations()) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ParticipantTrialFrame1280x720)->Unit(benchmark::kMicrosecond);

void BM_ParticipantCountdownFrame1280x720(benchmark::State& state) {
  const ParticipantDisplay display(DisplayConfig{});
  Image frame = display.MakeFrame();
  ParticipantScreen s = MovingScreen(0);
  s.kind = ScreenKind::kCountdown;
  for (auto _ : state) {
    display.Draw(s, &frame);
    benchmark::DoNotOptimize(frame.data());
  }
}
BENCHMARK(BM_ParticipantCountdownFrame1280x720)->Unit(benchmark::kMicrosecond);

void BM_OperatorConsole1280x720(benchmark::State& state) {
  const ParticipantDisplay display(DisplayConfig{});
  Image participant = display.MakeFrame();
  display.Draw(MovingScreen(5), &participant);
  const OperatorConsole console;
  Image out = console.MakeFrame();
  ConsoleStatus status;
  status.participant_code = "P-017";
  status.session_number = 1;
  status.set_number = 2;
  status.set_count = 3;
  status.trial_number = 12;
  status.trial_count = 30;
  status.live_pra_percent = 23.4;
  status.device_mode = "admittance";
  status.loop_jitter_p99_ms = 0.2;
  status.runner_state = RunnerState::kTrial;
  int i = 0;
  for (auto _ : state) {
    status.trial_time_s = (i++ % 1800) / 60.0;
    console.Draw(status, participant, &out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_OperatorConsole1280x720)->Unit(benchmark::kMicrosecond);

// Participant frames drawn and encoded to a video file: frames/s sustained.
void BM_VideoWrite1280x720(benchmark::State& state) {
  const hsc::test::TempDir dir("ui-bench");
  const VideoFormat format = state.range(0) == 0 ? VideoFormat::kMjpgAvi : VideoFormat::kMp4vMp4;
  const ParticipantDisplay display(DisplayConfig{});
  Image frame = display.MakeFrame();
  VideoSink sink(dir / (std::string("bench") + VideoExtension(format)), format, 60.0, 1280, 720);
  int i = 0;
  for (auto _ : state) {
    display.Draw(MovingScreen(i++), &frame);
    sink.Show(frame);
  }
  sink.Close();
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(format == VideoFormat::kMjpgAvi ? "MJPG/AVI" : "mp4v/MP4");
}
BENCHMARK(BM_VideoWrite1280x720)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// One replay frame (1280×960: scene + strip chart of a 30 s trial at its end) and encoding.
void BM_ReplayFrameWrite(benchmark::State& state) {
  std::vector<ReplaySample> samples;
  for (int i = 0; i <= 1800; ++i) {
    ReplaySample s;
    s.t_s = i / 60.0;
    s.x = hsc::core::State(std::sin(0.01 * i) * 3.0, 0.0, std::sin(0.003 * i), 0.0);
    s.u_user_mps2 = 10.0 * std::sin(0.05 * i);
    s.accepted = (i / 13) % 3 != 0;
    s.u_applied_mps2 = s.accepted ? s.u_user_mps2 : 0.0;
    samples.push_back(s);
  }
  const hsc::test::TempDir dir("ui-bench");
  const ReplayRenderer renderer(DisplayConfig{}, samples);
  Image frame = renderer.MakeFrame();
  VideoSink sink(dir / "replay.avi", VideoFormat::kMjpgAvi, 60.0, renderer.width_px(),
                 renderer.height_px());
  int k = 0;
  for (auto _ : state) {
    renderer.DrawFrame(renderer.frame_count() - 1 - (k++ % 60), &frame);
    sink.Show(frame);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplayFrameWrite)->Unit(benchmark::kMillisecond)->UseRealTime();

// The display loop as the app runs it offscreen: draw, then sleep to the next 60 fps slot.
// Reports the slots missed (dropped frames) and the worst wake-up lateness.
void BM_PacedLoop60Fps(benchmark::State& state) {
  const ParticipantDisplay display(DisplayConfig{});
  Image frame = display.MakeFrame();
  std::int64_t frames = 0;
  std::int64_t dropped = 0;
  double worst_late_s = 0.0;
  for (auto _ : state) {
    FramePacer pacer(60.0);
    for (int i = 0; i < 120; ++i) {
      display.Draw(MovingScreen(i), &frame);
      pacer.WaitForNextFrame();
    }
    frames += pacer.stats().frames;
    dropped += pacer.stats().dropped;
    worst_late_s = std::max(worst_late_s, pacer.stats().max_late_s);
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["dropped"] = static_cast<double>(dropped);
  state.counters["worst_late_ms"] = worst_late_s * 1e3;
}
BENCHMARK(BM_PacedLoop60Fps)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
