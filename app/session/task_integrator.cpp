#include "hsc/app/session/task_integrator.hpp"

namespace hsc::app {

TaskIntegrator::TaskIntegrator(const core::CartPendulumParams& params, double tick_s)
    : params_(params), tick_s_(tick_s) {}

void TaskIntegrator::Reset(const core::State& x0) {
  x_ = x0;
  x_[core::kTheta] = core::WrapAngle(x_[core::kTheta]);
}

const core::State& TaskIntegrator::Advance(std::span<const device::DeviceSample> samples) {
  for (const device::DeviceSample& sample : samples) {
    // The cart's own columns do not feed back into θ̈, so integrating the whole state with the
    // tick's acceleration and then overwriting the cart part is exact for the pendulum.
    x_ = core::Rk4Step(params_, x_, sample.cart_acc_mps2, tick_s_);
    x_[core::kCartPos] = sample.cart_pos_m;
    x_[core::kCartVel] = sample.cart_vel_mps;
  }
  return x_;
}

}  // namespace hsc::app
