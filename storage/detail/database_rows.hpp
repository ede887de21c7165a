#pragma once

// What the database's files for studies and enrolment (database_enrolment.cpp) and for sessions and
// trials (database_sessions.cpp) share: reading an optional time, checking a JSON object, and the
// audit event of an actor. Internal to storage.

#include <optional>
#include <string>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/records.hpp"
#include "hsc/storage/sqlite_connection.hpp"

namespace hsc::storage::detail {

/// The time in `column`, or none where it is NULL.
std::optional<UtcTime> OptionalTime(const Statement& s, int column);

/// @throws std::invalid_argument naming `what` when `text` is not a JSON object.
void RequireJsonObject(const std::string& text, const std::string& what);

/// An audit event of `what` by `actor` ("hsc" when the actor has no name).
AuditEvent Event(const Actor& actor, std::string what);

}  // namespace hsc::storage::detail
