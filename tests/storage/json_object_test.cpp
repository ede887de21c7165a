#include "hsc/storage/json_object.hpp"

#include <gtest/gtest.h>

namespace hsc::storage {
namespace {

TEST(JsonObject, AcceptsOneObject) {
  EXPECT_TRUE(IsJsonObject("{}"));
  EXPECT_TRUE(IsJsonObject(R"({"a": 1, "b": [true, null, "x"]})"));
  EXPECT_TRUE(IsJsonObject(" \n{\"nested\": {\"k\": 2.5}}\t"));
}

TEST(JsonObject, RefusesOtherValuesBrokenTextAndTrailingText) {
  for (const char* text :
       {"", "[]", "1", "\"text\"", "null", "{", "{\"a\": }", "{} {}", "{\"a\": 1} x", "not json"}) {
    EXPECT_FALSE(IsJsonObject(text)) << text;
  }
}

}  // namespace
}  // namespace hsc::storage
