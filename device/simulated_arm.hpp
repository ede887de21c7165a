#pragma once

// The simulated NACT-3D (it implements the real hardware interface, ARCHITECTURE §4): first-order
// velocity tracking of the commanded velocity, seeded Gaussian sensor noise, and a participant
// model pushing on the handle. All state, including the noise generator, lives in the object.
// A participant that replays recorded sensor readings gets no force noise added (the
// recording holds the noise of the arm it was made on), so the replay is exact.

#include <atomic>
#include <cstdint>
#include <memory>

#include "hsc/base/spsc_ring.hpp"
#include "hsc/device/arm_hardware.hpp"
#include "hsc/device/participant.hpp"
#include "hsc/device/rng.hpp"

namespace hsc::device {

struct SimulatedArmParams {
  double period_s = 0.001;                  ///< One Read/CommandVelocity pair advances this much.
  double velocity_time_constant_s = 0.005;  ///< Drives' first-order velocity tracking.
  double force_noise_n = 0.05;              ///< Sensor noise σ per axis (N).
  double position_noise_m = 0.0;            ///< Encoder noise σ per axis (m).
  Vec3 start_position_m{};
  std::uint64_t seed = 1;
};

class SimulatedArm final : public ArmHardware, public ParticipantPort {
 public:
  /// @throws std::invalid_argument for a non-positive period or time constant, negative noise.
  explicit SimulatedArm(const SimulatedArmParams& params,
                        std::unique_ptr<Participant> participant = nullptr);
  ~SimulatedArm() override;
  SimulatedArm(const SimulatedArm&) = delete;
  SimulatedArm& operator=(const SimulatedArm&) = delete;

  void Read(ArmReading* reading) override;
  /// Also advances the arm by one period towards the commanded velocity.
  void CommandVelocity(const Vec3& velocity_mps) override;

  void ObserveTaskState(const core::TaskState& state) override;
  void ObserveTrialStart() override;
  void ReplaceParticipant(std::unique_ptr<Participant> participant) override;

  /// Adds a force on the handle besides the participant's (tests: bumps, sensor faults).
  void SetExternalForce(const Vec3& force_n) { external_force_n_ = force_n; }

  const Vec3& position_m() const { return position_m_; }
  const Vec3& velocity_mps() const { return velocity_mps_; }

 private:
  void TakePendingParticipant();
  double WithPositionNoise(double position_m);

  SimulatedArmParams params_;
  double alpha_;  // exp(−dt/τ)
  Rng rng_;
  Vec3 position_m_{};
  Vec3 velocity_mps_{};
  Vec3 external_force_n_{};
  double time_s_ = 0.0;
  Participant* active_ = nullptr;               // owned; loop thread
  std::atomic<Participant*> pending_{nullptr};  // owned; host → loop
  base::SpscRing<Participant*> retired_{16};    // owned; loop → host, freed there
};

}  // namespace hsc::device
