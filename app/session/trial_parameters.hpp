#pragma once

// Every parameter a trial ran with, as one JSON object stored with the trial (ARCHITECTURE §3:
// "every parameter lives in one struct stored with each trial"), and the inverse for offline
// re-evaluation of a stored trial.

#include <string>

#include "hsc/app/session/session_runner.hpp"
#include "hsc/core/filter/shared_control.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"

namespace hsc::app {

std::string TrialParametersJson(const core::SharedControlParams& control,
                                const core::MetricParams& metrics, const RunnerTimings& timings,
                                const DeviceSetup& setup);

/// The shared-control parameters stored by TrialParametersJson.
/// @throws std::invalid_argument naming the field when the text is not such an object.
core::SharedControlParams SharedControlFromJson(const std::string& json_text);

}  // namespace hsc::app
