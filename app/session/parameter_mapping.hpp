#pragma once

// From a participant's schedule to the SessionPlan the runner executes. The protocol already
// holds core's parameter structs (protocols/protocol.hpp): a set's shared control is the
// protocol's controller with the set's criteria, and the metrics are the protocol's.

#include "hsc/app/session/session_plan.hpp"
#include "hsc/protocols/protocol.hpp"
#include "hsc/protocols/schedule.hpp"

namespace hsc::app {

/// The plan of `session_number` (1-based) of `schedule`, starting at the trial the cursor
/// names (1-based set and trial numbers) with its attempt number.
/// @throws std::invalid_argument when the session or the starting trial is not in it.
SessionPlan BuildSessionPlan(const protocols::Protocol& protocol,
                             const protocols::ParticipantSchedule& schedule, int session_number,
                             int first_set_number = 1, int first_trial = 1, int first_attempt = 1);

}  // namespace hsc::app
