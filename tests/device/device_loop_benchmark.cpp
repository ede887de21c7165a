// Cost of one device tick (Google Benchmark): DeviceLoop::Step with the simulated arm and a
// synthetic participant, and a whole lockstep command of 17 ticks.

#include <benchmark/benchmark.h>

#include <memory>

#include "hsc/device/clock.hpp"
#include "hsc/device/device_loop.hpp"
#include "hsc/device/participant_spec.hpp"
#include "hsc/device/simulated_arm.hpp"
#include "hsc/device/synthetic_participant.hpp"

namespace hsc::device {
namespace {

struct Bench {
  explicit Bench(ClockMode mode) {
    config.clock_mode = mode;
    arm = std::make_unique<SimulatedArm>(
        SimulatedArmParams{},
        std::make_unique<SyntheticParticipant>(ParticipantContextFor(config), 0.5, 3));
    loop = std::make_unique<DeviceLoop>(config, 1, *arm, clock, wall, arm.get());
    DeviceControl enable;
    enable.command_id = 1;
    enable.kind = ControlKind::kEnable;
    loop->PostControl(enable);
    loop->Service();
  }
  DeviceConfig config;
  SimulatedClock clock;
  SimulatedClock wall;
  std::unique_ptr<SimulatedArm> arm;
  std::unique_ptr<DeviceLoop> loop;
};

void BM_DeviceLoopStep(benchmark::State& state) {
  Bench bench(ClockMode::kRealTime);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  core::TaskState shown;
  shown.x << 2.5, 1.0, 0.0, 0.0;
  DeviceSampleBatch batch;
  std::uint64_t tick = 0;
  for (auto _ : state) {
    // As in a real-time run: a command and a displayed frame every 16 ticks.
    if (tick % 16 == 0) {
      command.seq = tick / 16 + 1;
      command.action =
          ((tick / 16) % 4 != 0) ? core::FilterAction::kAccept : core::FilterAction::kReject;
      bench.loop->PostFilterCommand(command);
      bench.loop->PostTaskState(shown);
      bench.loop->CollectSamples(&batch);
    }
    bench.clock.SleepUntilNs(bench.loop->next_deadline_ns());
    bench.loop->Step(bench.loop->next_deadline_ns());
    ++tick;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DeviceLoopStep);

void BM_DeviceLoopLockstepCommandOf17Ticks(benchmark::State& state) {
  Bench bench(ClockMode::kLockstep);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = 17;
  command.task_state.x << 2.5, 1.0, 0.0, 0.0;
  DeviceSampleBatch reply;
  for (auto _ : state) {
    ++command.seq;
    command.action =
        (command.seq % 4 != 0) ? core::FilterAction::kAccept : core::FilterAction::kReject;
    bench.loop->Lockstep(command, &reply);
    benchmark::DoNotOptimize(reply.samples[0].p_m);
  }
  state.SetItemsProcessed(state.iterations() * 17);
}
BENCHMARK(BM_DeviceLoopLockstepCommandOf17Ticks);

}  // namespace
}  // namespace hsc::device

BENCHMARK_MAIN();
