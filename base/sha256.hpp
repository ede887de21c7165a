#pragma once

// SHA-256 (FIPS 180-4): the fingerprints of protocol files and allocation tables.

#include <string>
#include <string_view>

namespace hsc::base {

/// The SHA-256 digest of `bytes` as 64 lowercase hexadecimal digits.
/// @throws std::runtime_error if the digest cannot be computed (OpenSSL failed).
std::string Sha256Hex(std::string_view bytes);

}  // namespace hsc::base
