#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "hsc/storage/records.hpp"

namespace hsc::storage {

class Connection;

/// Appends one event to the append-only `events` table (inside the caller's transaction, if
/// any). An event left at the epoch gets the current UTC time. Returns its id.
/// @throws std::invalid_argument when `who` or `what` is empty or details_json is not a JSON
/// object.
std::int64_t AppendEvent(Connection& connection, AuditEvent event);

/// Filters for ReadEvents; an empty field matches everything.
struct EventFilter {
  std::optional<std::int64_t> study_id = std::nullopt;
  std::optional<std::int64_t> participant_id = std::nullopt;
  std::optional<std::int64_t> session_id = std::nullopt;
  std::optional<std::int64_t> trial_id = std::nullopt;
  std::string what = {};
};

/// Events in the order they were written.
std::vector<AuditEvent> ReadEvents(Connection& connection, const EventFilter& filter = {});

}  // namespace hsc::storage
