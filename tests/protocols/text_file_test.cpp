#include "hsc/protocols/text_file.hpp"

#include <gtest/gtest.h>

#include <string>

namespace hsc::protocols {
namespace {

TEST(ImportedText, PlainUtf8IsAccepted) {
  EXPECT_FALSE(ImportedTextProblem("{\"a\": \"\xC3\xA9\"}").has_value());
  EXPECT_FALSE(ImportedTextProblem("").has_value());
}

TEST(ImportedTextFaults, AByteOrderMarkIsRefusedNamingIt) {
  const auto problem = ImportedTextProblem("\xEF\xBB\xBFprotocol_id,stratum");
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->rfind("expected UTF-8 without a byte-order mark, got one (EF BB BF)", 0), 0u)
      << *problem;
}

TEST(ImportedText, AMarkInsideTheTextIsNotAByteOrderMark) {
  EXPECT_FALSE(ImportedTextProblem("a\xEF\xBB\xBF").has_value());
}

}  // namespace
}  // namespace hsc::protocols
