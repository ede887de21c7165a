#pragma once

// Rules every text file the station imports follows (protocols, allocation tables).

#include <optional>
#include <string>
#include <string_view>

namespace hsc::protocols {

/// The UTF-8 byte-order mark, EF BB BF.
inline constexpr std::string_view kUtf8ByteOrderMark = "\xEF\xBB\xBF";

/// Why `text` is refused as an imported file's content, or nothing. A file starting with a
/// UTF-8 byte-order mark is refused rather than stripped: the station stores and hashes the
/// exact bytes it was given (a protocol's and an allocation table's SHA-256), and the same
/// table with and without a mark would otherwise be two different files that read the same.
std::optional<std::string> ImportedTextProblem(std::string_view text);

}  // namespace hsc::protocols
