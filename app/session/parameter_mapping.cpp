#include "hsc/app/session/parameter_mapping.hpp"

#include <stdexcept>
#include <string>

namespace hsc::app {

core::NominalControllerParams ToControllerParams(const protocols::TaskSettings& task,
                                                 const protocols::ControllerSettings& controller) {
  core::NominalControllerParams params = core::NominalControllerDefaults(task.model.coupling);
  params.model = task.model;
  params.period_s = controller.filter_period_s;
  const protocols::SacSettings& sac = controller.sac;
  params.sac.horizon_s = sac.horizon_s;
  params.sac.gamma = sac.gamma;
  params.sac.beta = sac.beta;
  params.sac.lambda0_s = sac.lambda0_s;
  params.sac.omega = sac.omega;
  params.sac.line_search_steps = sac.k_max + 1;  // k = 0 … k_max
  params.cost.q_theta = sac.q_diag[0];
  params.cost.q_theta_dot = sac.q_diag[1];
  params.cost.q_cart_pos = sac.q_diag[2];
  params.cost.q_cart_vel = sac.q_diag[3];
  params.cost.r_control = sac.r;
  // The upright LQR uses the same weights as SAC's running cost (ARCHITECTURE §3: no hand-tuned
  // gains).
  params.lqr.q_theta = sac.q_diag[0];
  params.lqr.q_theta_dot = sac.q_diag[1];
  params.lqr.q_cart_pos = sac.q_diag[2];
  params.lqr.q_cart_vel = sac.q_diag[3];
  params.lqr.r_control = sac.r;
  const protocols::LqrHandoverSettings& box = controller.lqr_handover;
  params.handover.enter_theta_rad = box.enter_abs_theta_rad;
  params.handover.enter_theta_dot_radps = box.enter_abs_theta_dot_radps;
  params.handover.exit_theta_rad = box.exit_abs_theta_rad;
  params.handover.exit_theta_dot_radps = box.exit_abs_theta_dot_radps;
  return params;
}

core::CriterionParams ToCriterionParams(const protocols::CriterionSettings& criterion) {
  core::CriterionParams params;
  switch (criterion.type) {
    case protocols::CriterionType::kNone:
      params.kind = core::CriterionKind::kNone;
      break;
    case protocols::CriterionType::kMig:
      params.kind = core::CriterionKind::kMig;
      params.mig_nominal = criterion.mig.nominal == protocols::MigNominal::kZero
                               ? core::MigNominal::kZero
                               : core::MigNominal::kController;
      break;
    case protocols::CriterionType::kOcip:
      params.kind = core::CriterionKind::kOcip;
      params.ocip_cone_angle_rad = criterion.ocip.gamma_rad;
      params.ocip_indifference_enabled = criterion.ocip.indifference_deadband_mps2.has_value();
      if (params.ocip_indifference_enabled) {
        params.ocip_indifference_mps2 = *criterion.ocip.indifference_deadband_mps2;
      }
      break;
  }
  return params;
}

core::SharedControlParams ToSharedControlParams(const protocols::Protocol& protocol,
                                                const protocols::AssistanceSettings& assistance) {
  core::SharedControlParams params;
  params.controller = ToControllerParams(protocol.task, protocol.controller);
  params.criterion = ToCriterionParams(assistance.criterion);
  if (assistance.shadow) params.shadow = ToCriterionParams(*assistance.shadow);
  return params;
}

core::MetricParams ToMetricParams(const protocols::MetricSettings& metrics,
                                  double filter_period_s) {
  core::MetricParams params;
  params.sample_period_s = filter_period_s;
  params.region_theta_rad = metrics.region_abs_theta_rad;
  params.region_theta_dot_radps = metrics.region_abs_theta_dot_radps;
  params.rms_variant = metrics.rms_variant == protocols::RmsVariant::kAngle
                           ? core::RmsVariant::kAngleOnly
                           : core::RmsVariant::kFullState;
  params.ergodic_basis_per_dim = metrics.ergodic_k;
  params.ergodic_theta_dot_half_range_radps = metrics.ergodic_theta_dot_limit_radps;
  params.pra_deadband_mps2 = metrics.pra_deadband_mps2;
  return params;
}

SessionPlan BuildSessionPlan(const protocols::Protocol& protocol,
                             const protocols::ParticipantSchedule& schedule, int session_number,
                             int first_set_number, int first_trial, int first_attempt) {
  const protocols::ScheduledSession* session = nullptr;
  for (const protocols::ScheduledSession& candidate : schedule.sessions) {
    if (candidate.number == session_number) session = &candidate;
  }
  if (session == nullptr) {
    throw std::invalid_argument("session " + std::to_string(session_number) +
                                " is not in the schedule of group '" + schedule.group_id + "'");
  }
  SessionPlan plan;
  plan.session_number = session_number;
  plan.metrics = ToMetricParams(protocol.metrics, protocol.controller.filter_period_s);
  plan.timings.countdown_s = schedule.timing.countdown_s;
  plan.timings.trial_s = schedule.timing.trial_duration_s;
  plan.timings.rest_between_trials_s = schedule.timing.rest_between_trials_s;
  plan.timings.rest_between_sets_s = schedule.timing.rest_between_sets_s;
  plan.initial_state = core::State(protocol.task.initial_theta_rad, 0.0, 0.0, 0.0);
  plan.first_index = -1;
  for (std::size_t s = 0; s < session->sets.size(); ++s) {
    const protocols::ScheduledSet& set = session->sets[s];
    plan.set_controls.push_back(ToSharedControlParams(protocol, set.assistance));
    for (int t = 1; t <= set.trials; ++t) {
      if (set.number == first_set_number && t == first_trial) {
        plan.first_index = static_cast<int>(plan.trials.size());
      }
      TrialPlan trial;
      trial.position.set_index = static_cast<int>(s);
      trial.position.trial_in_set = t - 1;
      trial.control_index = static_cast<int>(s);
      trial.assistance = protocols::ToString(set.assistance.criterion.type);
      plan.trials.push_back(trial);
    }
  }
  if (plan.first_index < 0) {
    throw std::invalid_argument("set " + std::to_string(first_set_number) + ", trial " +
                                std::to_string(first_trial) + " is not in session " +
                                std::to_string(session_number));
  }
  plan.first_attempt = first_attempt;
  return plan;
}

}  // namespace hsc::app
