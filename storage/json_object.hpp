#pragma once

// The one check storage makes of the parameters it is given to keep (a study's, a trial's):
// that they are one JSON object.

#include <string_view>

namespace hsc::storage {

/// True when `text` is exactly one JSON object (RFC 8259, nlohmann-json's parser; surrounding
/// whitespace allowed, nothing after it).
bool IsJsonObject(std::string_view text);

}  // namespace hsc::storage
