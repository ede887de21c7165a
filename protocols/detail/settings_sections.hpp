#pragma once

// The settings sections of a protocol (protocols/FORMAT.md): a criterion (applied or shadow), the
// task, the controller and the metrics, read into core's parameter structs. A field the file
// omits keeps core's default; the rules that tie the sections together are stated here once.

#include <string>

#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/filter/criterion_params.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/protocols/detail/json_fields.hpp"
#include "hsc/protocols/settings.hpp"

namespace hsc::protocols::detail {

/// The `task` section: core's model and what the protocol adds to it.
struct TaskSection {
  core::CartPendulumParams model;
  TaskSettings settings;
};

/// A shadow criterion must evaluate something: `none` is refused for it.
core::CriterionParams ReadCriterion(const Context& c, const Json& value, const std::string& pointer,
                                    bool shadow);

TaskSection ReadTask(const Context& c, const Json& value, const std::string& pointer);

/// The `controller` section over core's defaults for the coupling of `model` (the task's, which
/// the result holds). The upright LQR always takes SAC's running-cost weights.
core::NominalControllerParams ReadController(const Context& c, const Json& value,
                                             const std::string& pointer,
                                             const core::CartPendulumParams& model);

/// The `metrics` section over core's defaults; a trial is sampled once per filter period, so
/// sample_period_s is `filter_period_s`.
core::MetricParams ReadMetrics(const Context& c, const Json& value, const std::string& pointer,
                               double filter_period_s);

}  // namespace hsc::protocols::detail
