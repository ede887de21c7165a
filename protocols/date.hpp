#pragma once

// Calendar dates (whole days, no time zone) for consent, enrolment and session windows.

#include <chrono>
#include <string>
#include <string_view>

namespace hsc::protocols {

using Date = std::chrono::sys_days;

/// Parses "YYYY-MM-DD" (a real calendar date, years 1900–9999).
/// @throws std::invalid_argument naming the text and the expected form.
Date ParseDate(std::string_view text);

/// "YYYY-MM-DD".
std::string FormatDate(Date date);

}  // namespace hsc::protocols
