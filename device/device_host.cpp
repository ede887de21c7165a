#include "hsc/device/device_host.hpp"

#include <unistd.h>

#include <atomic>
#include <cstring>
#include <random>
#include <stdexcept>
#include <thread>

#include "hsc/device/clock.hpp"
#include "hsc/device/participant_spec.hpp"
#include "hsc/device/real_time.hpp"
#include "hsc/device/simulated_arm.hpp"

namespace hsc::device {

std::uint64_t NewIncarnationId() {
  std::random_device entropy;
  std::uint64_t id = (static_cast<std::uint64_t>(entropy()) << 32) ^ entropy();
  id ^= static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  id ^= static_cast<std::uint64_t>(getpid()) << 48;
  return id == 0 ? 1 : id;
}

namespace {

SimulatedArmParams ArmParams(const DeviceHostOptions& options) {
  SimulatedArmParams params;
  params.period_s = options.config.period_s;
  params.start_position_m = options.config.start_position_m;
  params.seed = options.arm_seed;
  return params;
}

// The model the arm starts with; a person's input device needs the loop's input slot, so it is
// handed over once the loop exists (DeviceHost's constructor).
std::unique_ptr<Participant> InitialParticipant(const ParticipantSpec& spec,
                                                const DeviceConfig& config) {
  if (spec.kind == ParticipantKind::kHumanInput) return nullptr;
  return MakeParticipant(spec, ParticipantContextFor(config));
}

}  // namespace

struct DeviceHost::Impl {
  Impl(const DeviceHostOptions& options, std::uint64_t incarnation)
      : lockstep(options.config.clock_mode == ClockMode::kLockstep),
        incarnation_id(incarnation),
        spec(ParseParticipantSpec(options.participant_spec.empty() ? "none"
                                                                   : options.participant_spec)),
        arm(ArmParams(options), InitialParticipant(spec, options.config)),
        loop(options.config, incarnation, arm, lockstep ? static_cast<Clock&>(simulated) : steady,
             steady, &arm) {}

  bool lockstep;
  std::uint64_t incarnation_id;
  ParticipantSpec spec;
  SteadyClock steady;
  SimulatedClock simulated;
  SimulatedArm arm;
  DeviceLoop loop;
  std::atomic<bool> stop{false};
  std::thread thread;
};

DeviceHost::DeviceHost(const DeviceHostOptions& options, std::uint64_t incarnation_id)
    : impl_(std::make_unique<Impl>(options, incarnation_id)) {
  if (impl_->spec.kind == ParticipantKind::kHumanInput) {
    impl_->arm.ReplaceParticipant(
        MakeParticipant(impl_->spec, impl_->loop.MakeParticipantContext()));
  }
}

DeviceHost::~DeviceHost() {
  Stop();
}

bool DeviceHost::lockstep() const {
  return impl_->lockstep;
}

std::uint64_t DeviceHost::incarnation_id() const {
  return impl_->incarnation_id;
}

LockstepResult DeviceHost::Lockstep(const FilterCommand& command, DeviceSampleBatch* reply) {
  return impl_->loop.Lockstep(command, reply);
}

void DeviceHost::Service() {
  impl_->loop.Service();
}

void DeviceHost::TryRealTimeForThisThread() {
  impl_->loop.SetRealTimeGrant(TryRealTimeSetup());
}

void DeviceHost::Start() {
  if (impl_->lockstep || impl_->thread.joinable()) return;
  impl_->stop = false;
  impl_->thread = std::thread([this] {
    impl_->loop.SetRealTimeGrant(TryRealTimeSetup());
    impl_->loop.RunFreeRunning(impl_->stop);
  });
}

void DeviceHost::Stop() {
  if (!impl_->thread.joinable()) return;
  impl_->stop = true;
  impl_->thread.join();
}

bool DeviceHost::PostFilterCommand(const FilterCommand& command) {
  return impl_->loop.PostFilterCommand(command);
}

void DeviceHost::PostTaskState(const core::TaskState& state) {
  impl_->loop.PostTaskState(state);
}

void DeviceHost::PostHandleInput(const HandleInput& input) {
  impl_->loop.PostHandleInput(input);
}

std::uint32_t DeviceHost::CollectSamples(DeviceSampleBatch* batch) {
  return impl_->loop.CollectSamples(batch);
}

bool DeviceHost::PostControl(const DeviceControl& control) {
  const bool queued = impl_->loop.PostControl(control);
  if (impl_->lockstep) impl_->loop.Service();
  return queued;
}

DeviceStatus DeviceHost::Status() {
  return impl_->loop.Status();
}

double DeviceHost::CommandGapMaxS() const {
  return impl_->loop.command_gap_max_s();
}

void DeviceHost::HoldForShutdown(std::chrono::milliseconds max) {
  // Safe hold first: latched, velocity ramped to zero, forces ignored.
  impl_->loop.RequestShutdownHold();
  // At rest when the newest sample's model velocity is zero (the ramp ends exactly at 0).
  DeviceSampleBatch batch;
  const auto at_rest = [&] {
    const std::uint32_t n = impl_->loop.CollectSamples(&batch);
    return n > 0 && batch.samples[n - 1].mode != DeviceMode::kEnabled &&
           batch.samples[n - 1].v_mps == 0.0;
  };
  if (impl_->lockstep) {
    // Device time runs only when stepped: run the ramp here, tick by tick.
    const auto ticks = static_cast<std::int64_t>(static_cast<double>(max.count()) * 1e-3 /
                                                 impl_->loop.config().period_s);
    for (std::int64_t i = 0; i < ticks; ++i) {
      impl_->loop.RunTicks(1);
      if (at_rest()) return;
    }
  } else if (impl_->thread.joinable()) {
    const auto deadline = std::chrono::steady_clock::now() + max;
    while (std::chrono::steady_clock::now() < deadline && !at_rest()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
}

}  // namespace hsc::device
