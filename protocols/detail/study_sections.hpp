#pragma once

// The study-design sections of a protocol (protocols/FORMAT.md): the groups, the assistance per
// (group, session, set), the stratification factors and the eligibility criteria.

#include <string>
#include <vector>

#include "hsc/protocols/detail/json_fields.hpp"
#include "hsc/protocols/protocol.hpp"

namespace hsc::protocols::detail {

std::vector<Group> ReadGroups(const Context& c, const Json& value, const std::string& pointer);

/// Every entry's group, session and set must be one of these.
std::vector<AssistanceEntry> ReadAssistance(const Context& c, const Json& value,
                                            const std::string& pointer,
                                            const std::vector<Group>& groups,
                                            const std::vector<SessionSpec>& sessions);

std::vector<StratificationFactor> ReadStratification(const Context& c, const Json& value,
                                                     const std::string& pointer);

EligibilityCriteria ReadEligibility(const Context& c, const Json& value,
                                    const std::string& pointer);

}  // namespace hsc::protocols::detail
