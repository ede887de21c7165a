#pragma once

// A protocol file's text parsed as JSON, stricter than JSON itself (protocols/FORMAT.md): a
// byte-order mark or other imported-text problem, a key twice in one object, nesting deeper than
// 32 and numbers beyond a double are refused, naming the line and column or the pointer.

#include <string_view>

#include "hsc/protocols/detail/json_fields.hpp"

namespace hsc::protocols::detail {

/// @throws ProtocolError (through `c`) for text that is not such JSON.
Json ParseJson(const Context& c, std::string_view text);

}  // namespace hsc::protocols::detail
