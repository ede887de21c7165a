#include "hsc/protocols/date.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hsc::protocols {
namespace {

TEST(Date, ParsesAndFormatsRoundTrip) {
  for (const char* text : {"2024-02-29", "1999-12-31", "2026-01-01", "9999-12-31"}) {
    EXPECT_EQ(FormatDate(ParseDate(text)), text);
  }
}

TEST(Date, CountsDaysAcrossMonthsAndLeapYears) {
  EXPECT_EQ(ParseDate("2024-02-28") + std::chrono::days{2}, ParseDate("2024-03-01"));
  EXPECT_EQ(ParseDate("2023-02-28") + std::chrono::days{1}, ParseDate("2023-03-01"));
  // 1970-01-01 is day 0 of sys_days.
  EXPECT_EQ(ParseDate("1970-01-02").time_since_epoch().count(), 1);
}

TEST(Date, RefusesWhatIsNotACalendarDate) {
  for (const char* text : {"2023-02-29", "2024-13-01", "2024-1-01", "24-01-01", "2024/01/01",
                           "2024-01-32", "", "abcd-ef-gh", "1899-12-31"}) {
    EXPECT_THROW(ParseDate(text), std::invalid_argument) << text;
  }
  try {
    ParseDate("2023-02-29");
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "date \"2023-02-29\": expected a calendar date YYYY-MM-DD");
  }
}

}  // namespace
}  // namespace hsc::protocols
