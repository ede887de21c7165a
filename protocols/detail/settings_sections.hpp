#pragma once

// The settings sections of a protocol (protocols/FORMAT.md): a criterion (applied or shadow), the
// task, the controller and the metrics, each field defaulted when omitted (settings.hpp).

#include <string>

#include "hsc/protocols/detail/json_fields.hpp"
#include "hsc/protocols/settings.hpp"

namespace hsc::protocols::detail {

/// A shadow criterion must evaluate something: `none` is refused for it.
CriterionSettings ReadCriterion(const Context& c, const Json& value, const std::string& pointer,
                                bool shadow);

TaskSettings ReadTask(const Context& c, const Json& value, const std::string& pointer);

ControllerSettings ReadController(const Context& c, const Json& value, const std::string& pointer);

MetricSettings ReadMetrics(const Context& c, const Json& value, const std::string& pointer);

}  // namespace hsc::protocols::detail
