#include "hsc/base/utc_time.hpp"

#include <gtest/gtest.h>

#include <ctime>
#include <stdexcept>

namespace hsc::base {
namespace {

TEST(UtcTime, FormatsIso8601UtcWithMilliseconds) {
  // 2026-03-01T09:30:00.250Z, from timegm (an independent calendar).
  std::tm tm{};
  tm.tm_year = 2026 - 1900;
  tm.tm_mon = 2;
  tm.tm_mday = 1;
  tm.tm_hour = 9;
  tm.tm_min = 30;
  const std::time_t seconds = timegm(&tm);
  const UtcTime t{std::chrono::milliseconds(static_cast<std::int64_t>(seconds) * 1000 + 250)};
  EXPECT_EQ(FormatUtc(t), "2026-03-01T09:30:00.250Z");
  EXPECT_EQ(ParseUtc("2026-03-01T09:30:00.250Z"), t);
  EXPECT_EQ(ParseUtc("2026-03-01T09:30:00.25Z"), t);
  EXPECT_EQ(ParseUtc("2026-03-01T09:30:00Z"), t - std::chrono::milliseconds(250));
}

TEST(UtcTime, RoundTripsAcrossLeapDaysAndYears) {
  for (std::int64_t ms = -86'400'000LL * 400; ms < 86'400'000LL * 365 * 80;
       ms += 86'399'999LL * 7) {
    const UtcTime t{std::chrono::milliseconds(ms)};
    EXPECT_EQ(ParseUtc(FormatUtc(t)), t) << FormatUtc(t);
  }
}

TEST(UtcTime, MalformedTextIsRefused) {
  for (const char* bad :
       {"", "2026-03-01", "2026-03-01 09:30:00Z", "2026-02-30T00:00:00Z", "2026-03-01T24:00:00Z",
        "2026-03-01T09:30:00+01:00", "2026-03-01T09:30:00.Z"}) {
    EXPECT_THROW(ParseUtc(bad), std::invalid_argument) << bad;
  }
}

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
}  // namespace hsc::base
