#include "hsc/base/sha256.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::base {
namespace {

// FIPS 180-4 / NIST CSRC example vectors.
TEST(Sha256, MatchesTheNistExamples) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(
      Sha256Hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopq"
                "klmnopqrlmnopqrsmnopqrstnopqrstu"),
      "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, OneChangedByteChangesTheDigest) {
  EXPECT_NE(Sha256Hex(R"({"groups": 2})"), Sha256Hex(R"({"groups": 3})"));
}

std::string Sha256sumOf(const std::string& path) {
  const std::string command = "sha256sum '" + path + "'";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return "";
  char buffer[128] = {};
  const std::size_t n = std::fread(buffer, 1, 64, pipe);
  pclose(pipe);
  return std::string(buffer, n);
}

// Every length around the padding boundaries (55/56/64 bytes) against coreutils' sha256sum.
TEST(Sha256, AgreesWithSha256sumAcrossPaddingBoundaries) {
  const hsc::test::TempDir dir;
  std::mt19937 rng(42);
  for (std::size_t length :
       {0u, 1u, 54u, 55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 127u, 128u, 129u, 1000u, 4097u}) {
    std::string data(length, '\0');
    for (char& c : data) c = static_cast<char>(rng() & 0xff);
    const std::string path = (dir.path() / ("data" + std::to_string(length))).string();
    std::ofstream(path, std::ios::binary) << data;
    EXPECT_EQ(Sha256Hex(data), Sha256sumOf(path)) << "length " << length;
  }
}

}  // namespace
}  // namespace hsc::base
