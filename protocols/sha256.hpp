#pragma once

// SHA-256 (FIPS 180-4), used to fingerprint allocation tables.

#include <string>
#include <string_view>

namespace hsc::protocols {

/// The SHA-256 digest of `data` as 64 lowercase hexadecimal digits.
std::string Sha256Hex(std::string_view data);

}  // namespace hsc::protocols
