#pragma once

// UTC instants and calendar dates as text: what the database, the recovery files and the export
// store (ISO 8601 UTC with milliseconds) and what protocols, consent and schedules speak (whole
// days, YYYY-MM-DD).

#include <chrono>
#include <string>
#include <string_view>

namespace hsc::base {

/// A UTC wall-clock instant with millisecond resolution.
using UtcTime = std::chrono::sys_time<std::chrono::milliseconds>;

/// A calendar date (a whole UTC day, no time zone).
using Date = std::chrono::sys_days;

/// The current UTC time, truncated to milliseconds.
UtcTime NowUtc();

/// ISO 8601 UTC with milliseconds: "2026-03-01T09:30:00.250Z".
std::string FormatUtc(UtcTime time);

/// Parses what FormatUtc writes (the fraction may have 0 to 3 digits).
/// @throws std::invalid_argument naming the text and the expected form.
UtcTime ParseUtc(std::string_view text);

/// Parses "YYYY-MM-DD" (a real calendar date, years 1900–9999).
/// @throws std::invalid_argument naming the text and the expected form.
Date ParseDate(std::string_view text);

/// "YYYY-MM-DD".
std::string FormatDate(Date date);

}  // namespace hsc::base
