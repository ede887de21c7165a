#include "hsc/app/session/parameter_mapping.hpp"

#include <stdexcept>
#include <string>

namespace hsc::app {
namespace {

// The protocol's controller with the set's applied criterion and its shadow (kind kNone when
// the set has none).
core::SharedControlParams SharedControlFor(const protocols::Protocol& protocol,
                                           const protocols::AssistanceSettings& assistance) {
  core::SharedControlParams params;
  params.controller = protocol.controller;
  params.criterion = assistance.criterion;
  params.shadow = assistance.shadow.value_or(core::CriterionParams{});
  return params;
}

}  // namespace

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
  plan.metrics = protocol.metrics;
  plan.timings.countdown_s = schedule.timing.countdown_s;
  plan.timings.trial_s = schedule.timing.trial_duration_s;
  plan.timings.rest_between_trials_s = schedule.timing.rest_between_trials_s;
  plan.timings.rest_between_sets_s = schedule.timing.rest_between_sets_s;
  plan.initial_state = core::State(protocol.task.initial_theta_rad, 0.0, 0.0, 0.0);
  plan.first_index = -1;
  for (std::size_t s = 0; s < session->sets.size(); ++s) {
    const protocols::ScheduledSet& set = session->sets[s];
    plan.set_controls.push_back(SharedControlFor(protocol, set.assistance));
    for (int t = 1; t <= set.trials; ++t) {
      if (set.number == first_set_number && t == first_trial) {
        plan.first_index = static_cast<int>(plan.trials.size());
      }
      TrialPlan trial;
      trial.position.set_index = static_cast<int>(s);
      trial.position.trial_in_set = t - 1;
      trial.control_index = static_cast<int>(s);
      trial.assistance = core::ToString(set.assistance.criterion.kind);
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
