#pragma once

// The hybrid filter (the paper's Algorithm 1): an accepted input passes, saturated to ±u_sat;
// a rejected one becomes 0 (the robot holds velocity), or u_c in the optional replace mode.
// Inputs of any size n_u ≥ 1 (saturation is per component). Real-time safe.

#include <cstdint>
#include <span>
#include <string_view>

namespace hsc::core {

/// What a rejection applies: zero (the studies) or the controller's u_c (research option).
enum class RejectAction { kZero, kReplaceWithController };

std::string_view ToString(RejectAction action);
/// "zero" or "replace"; throws std::invalid_argument naming the text otherwise.
RejectAction ParseRejectAction(std::string_view text);

/// What the filter did with one (scalar) input; the robot carries it out on the cart axis
/// (ARCHITECTURE §4, "One filter period"). The values are those of the FilterCommand on the wire.
enum class FilterAction : std::uint8_t {
  kAccept = 0,    ///< Accepted, within ±u_sat: u_applied = u_user.
  kSaturate = 1,  ///< Accepted, beyond ±u_sat: u_applied = ±u_sat.
  kReject = 2,    ///< Rejected: u_applied = 0 (the robot holds the velocity).
  kReplace = 3,   ///< Rejected and replaced: u_applied = u_c (research option).
};

/// Whether the participant's input drives the task under this action.
constexpr bool Accepted(FilterAction action) {
  return action == FilterAction::kAccept || action == FilterAction::kSaturate;
}

struct HybridFilterParams {
  RejectAction on_reject = RejectAction::kZero;
};

/// The action the filter takes for a scalar input (what ApplyHybridFilter computes).
FilterAction HybridFilterAction(const HybridFilterParams& params, double u_sat_mps2, bool accepted,
                                double u_user);

/// u_applied for inputs of size n_u (all three spans the same size; programmer error
/// otherwise). u_c is used as it is (the controller already saturates it).
void ApplyHybridFilter(const HybridFilterParams& params, double u_sat_mps2, bool accepted,
                       std::span<const double> u_user, std::span<const double> u_c,
                       std::span<double> u_applied);

/// Scalar form.
double ApplyHybridFilter(const HybridFilterParams& params, double u_sat_mps2, bool accepted,
                         double u_user, double u_c);

}  // namespace hsc::core
