#pragma once

// The pendulum half of the task state, integrated by the app over each batch of device ticks
// (ARCHITECTURE §4: "integrate θ, θ̇ over them exactly; the cart part comes from the device").

#include <span>

#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/device/messages.hpp"

namespace hsc::app {

/// Advances θ, θ̇ through a batch of 1 kHz device samples. Convention (shared with the device
/// loop): sample k carries the cart state at the end of its tick and the cart acceleration
/// u = k_cart·a held during that tick, so θ is integrated with one RK4 step of the tick's
/// length per sample, with that sample's u. The cart position and velocity are taken from the
/// newest sample as they are (the device owns the cart). Real-time safe.
class TaskIntegrator {
 public:
  /// @param tick_s  the device's tick length (1 ms at 1 kHz).
  TaskIntegrator(const core::CartPendulumParams& params, double tick_s);

  /// Starts a trial from `x0` (the paper: at rest hanging down, θ = π).
  void Reset(const core::State& x0);

  /// Integrates over `samples`, in order; returns the task state after the last one.
  const core::State& Advance(std::span<const device::DeviceSample> samples);

  const core::State& state() const { return x_; }

 private:
  core::CartPendulumParams params_;
  double tick_s_;
  core::State x_ = core::State::Zero();
};

}  // namespace hsc::app
