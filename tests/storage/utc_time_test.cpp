#include "hsc/storage/utc_time.hpp"

#include <gtest/gtest.h>

#include <ctime>

namespace hsc::storage {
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

}  // namespace
}  // namespace hsc::storage
