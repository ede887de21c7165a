#pragma once

// From a protocol's settings (protocols/settings.hpp) to core's parameter structs, and from a
// participant's schedule to the SessionPlan the runner executes. The protocol pins down
// everything a trial does; this is the one place that translates it.

#include "hsc/app/session/session_plan.hpp"
#include "hsc/core/filter/shared_control.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/protocols/protocol.hpp"
#include "hsc/protocols/schedule.hpp"

namespace hsc::app {

core::NominalControllerParams ToControllerParams(const protocols::TaskSettings& task,
                                                 const protocols::ControllerSettings& controller);
core::CriterionParams ToCriterionParams(const protocols::CriterionSettings& criterion);
core::SharedControlParams ToSharedControlParams(const protocols::Protocol& protocol,
                                                const protocols::AssistanceSettings& assistance);
core::MetricParams ToMetricParams(const protocols::MetricSettings& metrics, double filter_period_s);

/// The plan of `session_number` (1-based) of `schedule`, starting at the trial the cursor
/// names (1-based set and trial numbers) with its attempt number.
/// @throws std::invalid_argument when the session or the starting trial is not in it.
SessionPlan BuildSessionPlan(const protocols::Protocol& protocol,
                             const protocols::ParticipantSchedule& schedule, int session_number,
                             int first_set_number = 1, int first_trial = 1, int first_attempt = 1);

}  // namespace hsc::app
