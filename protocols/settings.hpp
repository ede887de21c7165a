#pragma once

// The parameters a protocol pins down for every trial: the task model, the controller, the
// acceptance criteria and the metrics (ARCHITECTURE §3). Plain, fully defaulted structs; the app
// maps them onto core's own parameter structs. protocols/FORMAT.md documents every field.

#include <array>
#include <numbers>
#include <optional>

#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::protocols {

/// The cart-pendulum task of a trial.
struct TaskSettings {
  core::CartPendulumParams model;               ///< Dynamics, coupling and input saturation.
  double initial_theta_rad = std::numbers::pi;  ///< Start at rest hanging down (θ = π).
  double track_half_length_m = 5.0;             ///< Displayed cart track, ± this from centre.
  double cart_per_arm = 10.0;                   ///< k_cart: metres of cart per metre of arm.
  friend bool operator==(const TaskSettings& a, const TaskSettings& b);
};

/// Sequential Action Control (Ansari & Murphey 2016) as the nominal controller.
struct SacSettings {
  double horizon_s = 1.5;  ///< Prediction horizon T.
  double gamma = -10.0;    ///< γ_sac in α_d = γ_sac · J1; negative.
  double beta = 1.0;       ///< Exponent of the (t − t0)^β timing term.
  double lambda0_s = 0.5;  ///< Longest control duration λ0.
  double omega = 0.55;     ///< Line-search factor ω in λ = λ0 ω^k.
  int k_max = 6;           ///< Last line-search step k.
  std::array<double, 4> q_diag{200.0, 0.0, 50.0, 10.0};  ///< Q = diag over [θ, θ̇, x_c, ẋ_c].
  double r = 0.3;                                        ///< Control weight R.
  bool operator==(const SacSettings&) const = default;
};

/// The SAC ↔ LQR hand-over box with hysteresis.
struct LqrHandoverSettings {
  double enter_abs_theta_rad = 0.15;       ///< LQR takes over when |θ| is below this ...
  double enter_abs_theta_dot_radps = 0.6;  ///< ... and |θ̇| is below this.
  double exit_abs_theta_rad = 0.25;        ///< SAC takes back when |θ| exceeds this ...
  double exit_abs_theta_dot_radps = 1.0;   ///< ... or |θ̇| exceeds this.
  bool operator==(const LqrHandoverSettings&) const = default;
};

/// The nominal controller (SAC far from upright, LQR near it) and the filter's rate.
struct ControllerSettings {
  SacSettings sac;
  LqrHandoverSettings lqr_handover;
  double filter_period_s = 1.0 / 60.0;  ///< t_s: one controller and criterion step.
  bool operator==(const ControllerSettings&) const = default;
};

/// Which acceptance criterion judges the participant's input.
enum class CriterionType { kNone, kMig, kOcip };

/// The MIG criterion's nominal schedule u1.
enum class MigNominal {
  kZero,        ///< u1 = 0 (the lab's implementation; the default).
  kController,  ///< u1 = the controller's current open-loop schedule (the paper's text).
};

struct MigSettings {
  MigNominal nominal = MigNominal::kZero;
  bool operator==(const MigSettings&) const = default;
};

struct OcipSettings {
  double gamma_rad = std::numbers::pi / 2.0;  ///< Largest accepted angle between u_c and u_user.
  /// Accept whatever the user does while |u_c| is below this (m/s²); off when empty.
  std::optional<double> indifference_deadband_mps2;
  bool operator==(const OcipSettings&) const = default;
};

/// One criterion with its parameters; only the member matching `type` is meaningful.
struct CriterionSettings {
  CriterionType type = CriterionType::kNone;
  MigSettings mig;
  OcipSettings ocip;
  bool operator==(const CriterionSettings&) const = default;
};

/// What judges a trial's inputs: the applied criterion, and optionally a shadow criterion that
/// is evaluated and stored but never applied (so unassisted trials get a would-be PRA).
struct AssistanceSettings {
  CriterionSettings criterion;
  std::optional<CriterionSettings> shadow;
  bool operator==(const AssistanceSettings&) const = default;
};

/// Which RMS error a trial reports.
enum class RmsVariant {
  kAngle,      ///< sqrt(mean θ²)/π, θ wrapped (the paper's values).
  kFullState,  ///< Over the whole state; mixes units, an option only.
};

/// Every per-trial metric parameter (stored with each trial).
struct MetricSettings {
  double region_abs_theta_rad = 0.15;           ///< Success region |θ| ≤ this ...
  double region_abs_theta_dot_radps = 0.6;      ///< ... and |θ̇| ≤ this.
  int ergodic_k = 10;                           ///< K: cosine basis k_i = 0 … K−1.
  double ergodic_theta_dot_limit_radps = 10.0;  ///< Domain θ̇ ∈ [−L, L]; θ ∈ [−π, π].
  double pra_deadband_mps2 = 0.5;               ///< An action is |u_user| above this.
  RmsVariant rms_variant = RmsVariant::kAngle;
  bool operator==(const MetricSettings&) const = default;
};

/// Names as they appear in protocol files.
const char* ToString(CriterionType type);
const char* ToString(MigNominal nominal);
const char* ToString(RmsVariant variant);

}  // namespace hsc::protocols
