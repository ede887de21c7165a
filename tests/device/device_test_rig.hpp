#pragma once

// Shared fixtures of the device tests: an ideal arm that records what it was told, and a
// lockstep rig (device loop + simulated clocks) with helpers to enable and command it.

#include <memory>
#include <vector>

#include "hsc/device/arm_hardware.hpp"
#include "hsc/device/clock.hpp"
#include "hsc/device/device_config.hpp"
#include "hsc/device/device_loop.hpp"
#include "hsc/device/messages.hpp"

namespace hsc::device::test {

/// Tracks velocity commands perfectly (position integrates them exactly) and reads back a
/// force the test sets. Records every velocity command.
class IdealArm final : public ArmHardware {
 public:
  explicit IdealArm(double period_s) : period_s_(period_s) { commands.reserve(1 << 16); }
  void Read(ArmReading* reading) override {
    reading->force_n = force_n;
    reading->position_m = position_m;
  }
  void CommandVelocity(const Vec3& velocity_mps) override {
    for (int i = 0; i < 3; ++i) position_m[i] += velocity_mps[i] * period_s_;
    if (commands.size() < commands.capacity()) commands.push_back(velocity_mps);
  }
  Vec3 force_n{};
  Vec3 position_m{};
  std::vector<Vec3> commands;

 private:
  double period_s_;
};

inline DeviceConfig LockstepConfig() {
  DeviceConfig config;
  config.clock_mode = ClockMode::kLockstep;
  return config;
}

/// A device loop on simulated device and wall clocks, driven in lockstep (or, with
/// ClockMode::kRealTime, through the real-time hand-offs and RunTicks).
struct Rig {
  explicit Rig(const DeviceConfig& config, ArmHardware* arm_in = nullptr,
               ParticipantPort* participants = nullptr)
      : ideal(config.period_s),
        arm(arm_in != nullptr ? arm_in : &ideal),
        loop(std::make_unique<DeviceLoop>(config, 42, *arm, clock, wall, participants)) {}

  DeviceStatus Control(DeviceControl control) {
    control.command_id = ++control_id;
    loop->PostControl(control);
    loop->Service();
    return loop->Status();
  }
  DeviceStatus Control(ControlKind kind) {
    DeviceControl control;
    control.kind = kind;
    return Control(control);
  }
  /// Posts a control for the next tick to take (real time: the tick services the queue).
  void Post(ControlKind kind) {
    DeviceControl control;
    control.command_id = ++control_id;
    control.kind = kind;
    loop->PostControl(control);
  }
  /// One lockstep command; returns its reply.
  DeviceSampleBatch Command(std::uint32_t ticks, FilterMode mode = FilterMode::kTrial,
                            bool accept = true) {
    FilterCommand command;
    command.seq = ++seq;
    command.mode = mode;
    command.action = (accept) ? core::FilterAction::kAccept : core::FilterAction::kReject;
    command.ticks_to_advance = ticks;
    DeviceSampleBatch reply;
    loop->Lockstep(command, &reply);
    return reply;
  }
  /// Runs `ticks` ticks in commands of at most 16, collecting every sample.
  std::vector<DeviceSample> Run(int ticks, FilterMode mode = FilterMode::kTrial,
                                bool accept = true) {
    std::vector<DeviceSample> samples;
    while (ticks > 0) {
      const int n = ticks < 16 ? ticks : 16;
      const DeviceSampleBatch reply = Command(static_cast<std::uint32_t>(n), mode, accept);
      samples.insert(samples.end(), reply.samples.begin(), reply.samples.begin() + reply.count);
      ticks -= n;
    }
    return samples;
  }

  SimulatedClock clock;
  SimulatedClock wall;
  IdealArm ideal;
  ArmHardware* arm;
  std::unique_ptr<DeviceLoop> loop;
  std::uint64_t seq = 0;
  std::uint64_t control_id = 0;
};

}  // namespace hsc::device::test
