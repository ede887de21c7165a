#pragma once

// What a protocol states about a trial beyond core's parameters (ARCHITECTURE §3, §6): the task's
// start and scale, and which criteria judge the participant's inputs in a set. The model, the
// controller, the criteria and the metrics are core's own structs (core::NominalControllerParams,
// core::CriterionParams, core::MetricParams) with core's defaults; the loader fills them from the
// file. protocols/FORMAT.md documents every field.

#include <numbers>
#include <optional>

#include "hsc/core/filter/criterion_params.hpp"

namespace hsc::protocols {

/// The task beyond core's model (core::CartPendulumParams, held with the controller's
/// parameters): where a trial starts and how the arm and the display scale the cart.
struct TaskSettings {
  double initial_theta_rad = std::numbers::pi;  ///< Start at rest hanging down (θ = π).
  double track_half_length_m = 5.0;             ///< Displayed cart track, ± this from centre.
  double cart_per_arm = 10.0;                   ///< k_cart: metres of cart per metre of arm.
  bool operator==(const TaskSettings&) const = default;
};

/// What judges a set's inputs: the applied criterion (kind kNone: unassisted), and optionally a
/// shadow criterion (never kNone) that is evaluated and stored but never applied, so unassisted
/// trials get a would-be PRA.
struct AssistanceSettings {
  core::CriterionParams criterion;
  std::optional<core::CriterionParams> shadow;
  bool operator==(const AssistanceSettings&) const = default;
};

}  // namespace hsc::protocols
