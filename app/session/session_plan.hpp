#pragma once

// What one session runs, resolved from the protocol and the participant's group before the
// session starts: every trial's position and the shared-control parameters of its set.

#include <string>
#include <vector>

#include "hsc/app/session/session_state_machine.hpp"
#include "hsc/core/filter/shared_control.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"

namespace hsc::app {

struct TrialPlan {
  PlannedTrial position;  ///< Set and trial within the set (0-based).
  /// Index into SessionPlan::set_controls: the shared control of this trial's set.
  int control_index = 0;
  /// "none", "mig" or "ocip": what the participant's group gets in this set.
  std::string assistance;
};

struct SessionPlan {
  std::string participant_code;
  int session_number = 1;  ///< 1-based, as the protocol counts sessions.
  std::vector<TrialPlan> trials;
  /// One per distinct set configuration; built before the session (SharedControl sizes its
  /// buffers and solves the LQR at construction, never during a trial).
  std::vector<core::SharedControlParams> set_controls;
  core::MetricParams metrics;
  RunnerTimings timings;
  /// The state each trial starts from (the paper: at rest hanging down). The cart part is
  /// replaced by the device's, which re-homes the arm to the start position between trials.
  core::State initial_state = core::State(3.141592653589793, 0.0, 0.0, 0.0);
  /// Resume: the plan index and attempt to start at.
  int first_index = 0;
  int first_attempt = 1;
};

}  // namespace hsc::app
