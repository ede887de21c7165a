#pragma once

// A model of the person pushing on the handle of a simulated arm. It perceives only what the
// participant would: the handle under their hand and the task state the display shows. It
// never sees u_c, ρ, the criterion, the acceptance or the success region.

#include <memory>

#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/core/model/task_state.hpp"
#include "hsc/device/arm_hardware.hpp"

namespace hsc::base {
template <typename T>
class TripleBuffer;
}  // namespace hsc::base

namespace hsc::device {

struct HandleInput;

/// The handle as felt, once per device tick.
struct HandleState {
  double time_s = 0.0;  ///< Device time.
  Vec3 position_m{};
  Vec3 velocity_mps{};
};

/// What a participant model knows about the device and the task it is shown (not the filter).
struct ParticipantContext {
  double period_s = 0.001;         ///< Device tick.
  double effective_mass_kg = 5.0;  ///< M of the admittance: force per m/s² of handle.
  double damping_nspm = 2.0;       ///< D of the admittance.
  double k_cart = 10.0;            ///< Cart metres per handle metre.
  double max_force_n = 60.0;       ///< Strongest push the person makes.
  core::CartPendulumParams task;   ///< The task's physics as the person has learned it.
  /// The device's newest reading of a person's input device (device/human_input.hpp), read on
  /// the loop thread; null where the host has none.
  base::TripleBuffer<HandleInput>* handle_input = nullptr;
};

class Participant {
 public:
  virtual ~Participant() = default;
  /// The display changed to `state` (at the device time of the next HandleForce call).
  /// Real-time safe.
  virtual void ObserveTaskState(const core::TaskState& state) = 0;
  /// The force the person applies to the handle during this tick (N). Real-time safe.
  virtual Vec3 HandleForce(const HandleState& handle) = 0;
  /// A trial starts: the next HandleForce call is its first device tick (what the person sees
  /// as the end of the countdown). Real-time safe.
  virtual void ObserveTrialStart() {}
  /// True when HandleForce returns a recorded force-sensor reading (a replay), which already
  /// holds the sensor's noise: the simulated arm then adds none of its own.
  virtual bool IsSensorRecording() const { return false; }
};

/// Nobody at the handle: zero force ("none").
class NoParticipant final : public Participant {
 public:
  void ObserveTaskState(const core::TaskState&) override {}
  Vec3 HandleForce(const HandleState&) override { return {}; }
};

/// The participant side of a simulated device, as the device loop drives it.
class ParticipantPort {
 public:
  virtual ~ParticipantPort() = default;
  /// Forwards the displayed task state to the participant. Real-time safe (loop thread).
  virtual void ObserveTaskState(const core::TaskState& state) = 0;
  /// Tells the participant that a trial starts at the next tick. Real-time safe (loop thread).
  virtual void ObserveTrialStart() = 0;
  /// Hands a new participant (nullptr: nobody pushes) to the loop thread, which takes it at
  /// its next tick. Host thread only (frees the model it replaced earlier); not real-time.
  virtual void ReplaceParticipant(std::unique_ptr<Participant> participant) = 0;
};

}  // namespace hsc::device
