#pragma once

// What the database's files for studies and enrolment (database_enrolment.cpp) and for sessions and
// trials (database_sessions.cpp) share: binding and reading a row's values in column order,
// reading an optional time, checking a JSON object, and the audit event of an actor. Internal to
// storage.

#include <cstdint>
#include <optional>
#include <string>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/records.hpp"
#include "hsc/storage/sqlite_connection.hpp"

namespace hsc::storage::detail {

/// The time in `column`, or none where it is NULL.
std::optional<UtcTime> OptionalTime(const Statement& s, int column);

/// One value bound to parameter `index`: a time as its UTC text, anything else as Statement::Bind
/// takes it.
inline void BindValue(Statement& s, int index, UtcTime time) {
  s.Bind(index, base::FormatUtc(time));
}
template <typename Value>
void BindValue(Statement& s, int index, const Value& value) {
  s.Bind(index, value);
}

/// Binds `values` to the parameters 1, 2, … of `s`, in the order of the statement's columns.
template <typename... Values>
void BindInOrder(Statement& s, const Values&... values) {
  int index = 0;
  (BindValue(s, ++index, values), ...);
}

/// One column read into a member of its type (a time from its UTC text; NULL as none).
inline void ReadColumn(const Statement& s, int column, std::int64_t& out) {
  out = s.Int(column);
}
inline void ReadColumn(const Statement& s, int column, std::string& out) {
  out = s.Text(column);
}
inline void ReadColumn(const Statement& s, int column, std::optional<double>& out) {
  out = s.OptionalReal(column);
}
inline void ReadColumn(const Statement& s, int column, UtcTime& out) {
  out = base::ParseUtc(s.Text(column));
}
inline void ReadColumn(const Statement& s, int column, std::optional<UtcTime>& out) {
  out = OptionalTime(s, column);
}

/// Reads the columns 0, 1, … of the current row of `s` into `members`, in that order.
template <typename... Members>
void ReadInOrder(const Statement& s, Members&... members) {
  int column = 0;
  (ReadColumn(s, column++, members), ...);
}

/// @throws std::invalid_argument naming `what` when `text` is not a JSON object.
void RequireJsonObject(const std::string& text, const std::string& what);

/// An audit event of `what` by `actor` ("hsc" when the actor has no name).
AuditEvent Event(const Actor& actor, std::string what);

}  // namespace hsc::storage::detail
