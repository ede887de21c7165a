#include "hsc/protocols/text_file.hpp"

namespace hsc::protocols {

std::optional<std::string> ImportedTextProblem(std::string_view text) {
  if (text.starts_with(kUtf8ByteOrderMark)) {
    return "expected UTF-8 without a byte-order mark, got one (EF BB BF) at the start of the "
           "file; save it as plain UTF-8 (\"UTF-8 without BOM\"): its SHA-256 is taken of the "
           "exact bytes";
  }
  return std::nullopt;
}

}  // namespace hsc::protocols
