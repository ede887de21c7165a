#include "hsc/protocols/detail/strict_json.hpp"

#include <gtest/gtest.h>

#include <string>

#include "../protocol_text.hpp"
#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::protocols::detail {
namespace {

using test::kMinimal;
using test::LoadError;

TEST(ProtocolLoaderFaults, AByteOrderMarkIsRefusedAsInAnAllocationTable) {
  EXPECT_EQ(LoadError(std::string("\xEF\xBB\xBF") + kMinimal)
                .rfind("p.json: (document): expected UTF-8 without a byte-order mark", 0),
            0u);
}

TEST(ProtocolLoader, DeepNestingIsRefusedNotRecursedInto) {
  std::string text = R"({"format": "hsc-protocol/1", "name": )";
  for (int i = 0; i < 5000; ++i) text += "[";
  for (int i = 0; i < 5000; ++i) text += "]";
  text += "}";
  try {
    ParseProtocol(text, "deep.json");
    FAIL() << "loaded";
  } catch (const ProtocolError& e) {
    EXPECT_NE(e.message().find("nesting at most 32 deep"), std::string::npos) << e.what();
  }
}

TEST(StrictJson, AKeyTwiceNamesItsPointerAndASyntaxErrorItsLineAndColumn) {
  const Context c("j.json");
  const auto twice = test::RefusalOf([&] { ParseJson(c, R"({"a": [1, {"b": 1, "b": 2}]})"); });
  ASSERT_TRUE(twice.has_value());
  EXPECT_EQ(twice->pointer(), "/a/1/b");
  EXPECT_EQ(twice->message(), "expected each key once in an object, got \"b\" twice");
  const auto syntax = test::RefusalOf([&] { ParseJson(c, "{\n  \"a\": ]\n}"); });
  ASSERT_TRUE(syntax.has_value());
  EXPECT_EQ(syntax->message(), "expected valid JSON; syntax error at line 2, column 8");
  EXPECT_EQ(ParseJson(c, "{\"a\": [1, 2]}").at("a").size(), 2u);
}

}  // namespace
}  // namespace hsc::protocols::detail
