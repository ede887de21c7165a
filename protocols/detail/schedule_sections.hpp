#pragma once

// The schedule sections of a protocol (protocols/FORMAT.md): the sessions with their day windows
// and sets of trials, the timing, and the check that a session stays a length a participant can
// sit through.

#include <string>
#include <vector>

#include "hsc/protocols/detail/json_fields.hpp"
#include "hsc/protocols/protocol.hpp"

namespace hsc::protocols::detail {

Timing ReadTiming(const Context& c, const Json& value, const std::string& pointer);

std::vector<SessionSpec> ReadSessions(const Context& c, const Json& value,
                                      const std::string& pointer);

// A session a participant can sit through: its trials, countdowns and rests together.
void CheckSessionLengths(const Context& c, const Protocol& p);

}  // namespace hsc::protocols::detail
