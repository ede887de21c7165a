#include "hsc/device/simulated_arm.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hsc::device {

SimulatedArm::SimulatedArm(const SimulatedArmParams& params,
                           std::unique_ptr<Participant> participant)
    : params_(params), alpha_(0.0), rng_(params.seed), position_m_(params.start_position_m) {
  auto require = [](bool ok, const char* name, double value, const char* expected) {
    if (ok) return;
    std::ostringstream why;
    why << "simulated arm " << name << "=" << value << ": expected " << expected;
    throw std::invalid_argument(why.str());
  };
  require(params.period_s > 0.0, "period_s", params.period_s, "> 0");
  require(params.velocity_time_constant_s > 0.0, "velocity_time_constant_s",
          params.velocity_time_constant_s, "> 0");
  require(params.force_noise_n >= 0.0, "force_noise_n", params.force_noise_n, ">= 0");
  require(params.position_noise_m >= 0.0, "position_noise_m", params.position_noise_m, ">= 0");
  alpha_ = std::exp(-params.period_s / params.velocity_time_constant_s);
  active_ = participant ? participant.release() : new NoParticipant();
}

SimulatedArm::~SimulatedArm() {
  delete active_;
  delete pending_.exchange(nullptr);
  Participant* retired = nullptr;
  while (retired_.TryPop(&retired)) delete retired;
}

void SimulatedArm::TakePendingParticipant() {
  if (pending_.load(std::memory_order_relaxed) == nullptr) return;
  Participant* next = pending_.exchange(nullptr, std::memory_order_acq_rel);
  if (next == nullptr) return;
  if (retired_.TryPush(active_)) {
    active_ = next;
    return;
  }
  // The host has not freed earlier models yet: try again next tick.
  Participant* expected = nullptr;
  if (!pending_.compare_exchange_strong(expected, next, std::memory_order_acq_rel)) {
    // A newer model arrived meanwhile; this one is superseded and retired later.
    if (!retired_.TryPush(next)) pending_.store(next);
  }
}

void SimulatedArm::Read(ArmReading* reading) {
  TakePendingParticipant();
  const HandleState handle{time_s_, position_m_, velocity_mps_};
  const Vec3 push = active_->HandleForce(handle);
  const double force_noise_n = active_->IsSensorRecording() ? 0.0 : params_.force_noise_n;
  // The three forces' normals first, then the three encoders': the normals come in pairs
  // (Rng::Normal), so the forces take one and a half pairs and the encoders, skipped at their
  // σ of 0, the rest without a logarithm.
  for (int i = 0; i < 3; ++i) {
    reading->force_n[i] = push[i] + external_force_n_[i] + force_noise_n * rng_.Normal();
  }
  for (int i = 0; i < 3; ++i) reading->position_m[i] = WithPositionNoise(position_m_[i]);
}

// The encoder's noise, and without it (σ = 0, the default) the same bits as p + 0·n, n being the
// normal drawn: p + (±0) is p for every finite p but −0, whose sum's sign depends on n's. So the
// normal is then only skipped (its draws taken, its logarithm not computed) and the draws
// after it are the same as if it had been computed.
double SimulatedArm::WithPositionNoise(double p) {
  const bool exact_without_draw =
      params_.position_noise_m == 0.0 && std::isfinite(p) && !(p == 0.0 && std::signbit(p));
  if (exact_without_draw) {
    rng_.SkipNormal();
    return p;
  }
  return p + params_.position_noise_m * rng_.Normal();
}

void SimulatedArm::CommandVelocity(const Vec3& velocity_mps) {
  // Exact first-order response to a velocity command held over one period.
  const double tau = params_.velocity_time_constant_s;
  for (int i = 0; i < 3; ++i) {
    const double gap = velocity_mps_[i] - velocity_mps[i];
    position_m_[i] += velocity_mps[i] * params_.period_s + gap * tau * (1.0 - alpha_);
    velocity_mps_[i] = velocity_mps[i] + gap * alpha_;
  }
  time_s_ += params_.period_s;
}

void SimulatedArm::ObserveTaskState(const core::TaskState& state) {
  active_->ObserveTaskState(state);
}

void SimulatedArm::ObserveTrialStart() {
  // A model handed over just before the trial hears of it too.
  TakePendingParticipant();
  active_->ObserveTrialStart();
}

void SimulatedArm::ReplaceParticipant(std::unique_ptr<Participant> participant) {
  Participant* retired = nullptr;
  while (retired_.TryPop(&retired)) delete retired;
  Participant* next = participant ? participant.release() : new NoParticipant();
  delete pending_.exchange(next, std::memory_order_acq_rel);
}

}  // namespace hsc::device
