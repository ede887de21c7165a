#pragma once

#include <string>
#include <string_view>

#include "hsc/storage/records.hpp"

namespace hsc::storage {

/// The current UTC time, truncated to milliseconds.
UtcTime NowUtc();

/// ISO 8601 UTC with milliseconds: "2026-03-01T09:30:00.250Z".
std::string FormatUtc(UtcTime time);

/// Parses what FormatUtc writes (the fraction may have 0 to 3 digits).
/// @throws std::invalid_argument naming the text and the expected form.
UtcTime ParseUtc(std::string_view text);

}  // namespace hsc::storage
