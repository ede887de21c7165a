#pragma once

// The composite nominal controller (ARCHITECTURE §3): SAC swings up; LQR on the linearisation at
// upright holds the pendulum inside the success box, with hysteresis on the handover. Its
// current open-loop schedule (SAC's kept plan, or the closed-loop LQR rollout used as an
// open-loop schedule) and the predicted states along it are available to the criteria.
// Deterministic: the same sequence of states gives bit-identical outputs.

#include <span>
#include <string_view>

#include "hsc/core/control/cost.hpp"
#include "hsc/core/control/horizon.hpp"
#include "hsc/core/control/lqr.hpp"
#include "hsc/core/control/sac.hpp"
#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core {

/// Everything the nominal controller depends on. Stored with each trial.
struct NominalControllerParams {
  CartPendulumParams model;
  CostParams cost;
  SacParams sac;
  LqrParams lqr;
  HandoverParams handover;
  double period_s = 1.0 / 60.0;  ///< Filter period t_s.
  bool operator==(const NominalControllerParams&) const = default;
};

/// Defaults of ARCHITECTURE §3 for a coupling (the SAC horizon depends on it).
NominalControllerParams NominalControllerDefaults(Coupling coupling = Coupling::kPaper);

/// Throws std::invalid_argument naming the field of the first bad value.
void Validate(const NominalControllerParams& params);

enum class ControllerMode { kSac, kLqr };

std::string_view ToString(ControllerMode mode);

class NominalController {
 public:
  /// Validates the parameters, solves the LQR and sizes every buffer. Throws
  /// std::invalid_argument on bad parameters.
  explicit NominalController(const NominalControllerParams& params);

  /// Back to the start of a trial: SAC mode, zero warm start. Real-time safe.
  void Reset();

  /// One controller tick at state x (θ any angle): updates the mode, computes the plan and
  /// returns u_c ∈ [−u_sat, u_sat] (m/s²). In SAC mode a companion horizon is simulated from x
  /// beside SAC's nominal (companion->computed says it was). Real-time safe.
  double Step(const State& x, CompanionHorizon* companion = nullptr);

  ControllerMode mode() const { return mode_; }
  /// The current open-loop schedule: u over the horizon steps, u[0] = u_c.
  std::span<const double> schedule() const { return plan().u; }
  /// The current plan: schedule, predicted states from x, and (if plan().adjoint_valid) the
  /// adjoint of the state cost along it.
  const Horizon& plan() const;
  /// Details of the last SAC step (meaningful when mode() was kSac at that step).
  const SacStepInfo& last_sac_step() const { return sac_info_; }
  const NominalControllerParams& params() const { return params_; }
  /// The upright LQR ({K 1×4, S 4×4}).
  const LqrResult& lqr() const { return lqr_; }

 private:
  void LqrRollout(const State& x);

  NominalControllerParams params_;
  LqrResult lqr_;
  Eigen::Matrix<double, 1, 4> gain_;
  SacWorkspace sac_;
  SacStepInfo sac_info_;
  Horizon lqr_plan_;
  ControllerMode mode_ = ControllerMode::kSac;
};

}  // namespace hsc::core
