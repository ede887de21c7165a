#include "hsc/protocols/detail/json_fields.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <optional>
#include <string>

#include "../protocol_text.hpp"
#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::protocols::detail {
namespace {

using test::kMinimal;

TEST(ProtocolLoader, PointerTokensAreEscaped) {
  std::string text = kMinimal;
  text.insert(1, R"("a/b~c": 1, )");
  try {
    ParseProtocol(text, "escaped.json");
    FAIL() << "loaded";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.pointer(), "/a~1b~0c");
  }
}

// The message of the ProtocolError `read` throws, or "(read)".
template <typename Read>
std::string Refusal(Read read) {
  const std::optional<ProtocolError> refused = test::RefusalOf(read);
  return refused ? refused->message() : "(read)";
}

TEST(JsonFields, NumbersAndIntegersAreReadWithinTheirRangesOrRefusedNamingThem) {
  const Context c("f.json");
  EXPECT_DOUBLE_EQ(ReadNumber(c, Json(0.5), "/x", "a length (m)", Positive()), 0.5);
  EXPECT_EQ(Refusal([&] { ReadNumber(c, Json(0.0), "/x", "a length (m)", Positive()); }),
            "expected a length (m) > 0, got 0.0");
  EXPECT_EQ(Refusal([&] {
              ReadNumber(c, Json(2.0), "/x", "a factor", Range{0.0, false, 1.0, false});
            }),
            "expected a factor in (0, 1), got 2.0");
  EXPECT_EQ(ReadInt(c, Json(3), "/n", "a count", 1, 5), 3);
  EXPECT_EQ(Refusal([&] { ReadInt(c, Json(3.0), "/n", "a count", 1, 5); }),
            "expected a count in [1, 5], got 3.0");
  EXPECT_EQ(Refusal([&] { ReadInt(c, Json(6), "/n", "a count", 1, 5); }),
            "expected a count in [1, 5], got 6");
  EXPECT_EQ(NonNegative().Text(), ">= 0");
}

TEST(JsonFields, ObjectsRefuseUnknownKeysAndNameMissingOnes) {
  const Context c("f.json");
  const Json value = Json::parse(R"({"a": 1, "b": true})");
  const ObjectReader o(c, value, "/o", {"a", "b", "c"});
  EXPECT_EQ(o.Required("a").get<int>(), 1);
  EXPECT_EQ(o.Optional("c"), nullptr);
  EXPECT_EQ(o.Pointer("c"), "/o/c");
  EXPECT_EQ(Refusal([&] { o.Required("c"); }), "missing required key \"c\"");
  EXPECT_EQ(Refusal([&] { const ObjectReader strict(c, value, "/o", {"a"}); }),
            "unknown key; expected one of a");
  EXPECT_EQ(Refusal([&] { ReadId(c, Json("has space"), "/id"); }),
            "expected an identifier (1-64 letters, digits, '_', '-' or '.'), got \"has space\"");
  EXPECT_EQ(Child("/a", std::string_view("x/y")), "/a/x~1y");
  EXPECT_EQ(Child("/a", std::size_t{2}), "/a/2");
}

// One parser per enumeration: core's. The file's text is read by it, and anything else is
// refused naming the pointer, every accepted value (core's spelling) and what was found.
TEST(JsonFields, ACoreEnumerationIsReadByCoresParserAndAnythingElseNamesTheAcceptedValues) {
  const Context c("f.json");
  const std::initializer_list<core::RmsVariant> variants = {core::RmsVariant::kAngleOnly,
                                                            core::RmsVariant::kFullState};
  EXPECT_EQ(ReadCoreEnum(c, Json("full-state"), "/m/rms_variant", variants, &core::ParseRmsVariant),
            core::RmsVariant::kFullState);
  const auto refused = test::RefusalOf(
      [&] { ReadCoreEnum(c, Json("angle"), "/m/rms_variant", variants, &core::ParseRmsVariant); });
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->pointer(), "/m/rms_variant");
  EXPECT_EQ(refused->message(), "expected one of angle-only, full-state, got \"angle\"");
  EXPECT_EQ(Refusal([&] {
              ReadCoreEnum(c, Json(2), "/m/rms_variant", variants, &core::ParseRmsVariant);
            }),
            "expected one of angle-only, full-state, got 2");
  EXPECT_EQ(ReadCoreEnum(c, Json("controller"), "/n",
                         {core::MigNominal::kZero, core::MigNominal::kController},
                         &core::ParseMigNominal),
            core::MigNominal::kController);
}

}  // namespace
}  // namespace hsc::protocols::detail
