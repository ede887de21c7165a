#include "hsc/protocols/sha256.hpp"

#include <openssl/evp.h>

#include <array>
#include <stdexcept>

// OpenSSL's SHA-256. storage/ has its own short call of the same function: storage needs
// no other folder's headers (ARCHITECTURE §2), so the two folders do not share this file.

namespace hsc::protocols {

std::string Sha256Hex(std::string_view data) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_Digest(data.data(), data.size(), digest.data(), &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256 of an allocation table: OpenSSL's EVP_Digest failed");
  }
  std::string hex;
  hex.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    hex.push_back("0123456789abcdef"[digest[i] >> 4]);
    hex.push_back("0123456789abcdef"[digest[i] & 0xF]);
  }
  return hex;
}

}  // namespace hsc::protocols
