#pragma once

// The task state as the participant sees it: what the display draws and what a participant
// model perceives. It carries nothing about the filter (no u_c, ρ, criterion or rejection), so
// neither the display nor a synthetic participant can know whether an input was rejected.

#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core {

struct TaskState {
  double trial_time_s = 0.0;  ///< Time since the trial started (s).
  State x = State::Zero();    ///< [θ, θ̇, x_c, ẋ_c] as displayed.
};

}  // namespace hsc::core
