#include "hsc/storage/utc_time.hpp"

#include <cstdio>
#include <stdexcept>

namespace hsc::storage {

namespace {

using std::chrono::days;
using std::chrono::milliseconds;

[[noreturn]] void ThrowBadTime(std::string_view text) {
  throw std::invalid_argument("time \"" + std::string(text) +
                              "\" is not ISO 8601 UTC; expected YYYY-MM-DDTHH:MM:SS[.sss]Z");
}

int ParseDigits(std::string_view text, std::size_t at, std::size_t count) {
  if (at + count > text.size()) ThrowBadTime(text);
  int value = 0;
  for (std::size_t i = at; i < at + count; ++i) {
    if (text[i] < '0' || text[i] > '9') ThrowBadTime(text);
    value = value * 10 + (text[i] - '0');
  }
  return value;
}

void Expect(std::string_view text, std::size_t at, char c) {
  if (at >= text.size() || text[at] != c) ThrowBadTime(text);
}

}  // namespace

UtcTime NowUtc() {
  return std::chrono::floor<milliseconds>(std::chrono::system_clock::now());
}

std::string FormatUtc(UtcTime time) {
  const auto day = std::chrono::floor<days>(time);
  const std::chrono::year_month_day date{day};
  const auto in_day = time - day;
  const auto ms = in_day.count();
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%04d-%02u-%02uT%02lld:%02lld:%02lld.%03lldZ",
                static_cast<int>(date.year()), static_cast<unsigned>(date.month()),
                static_cast<unsigned>(date.day()), static_cast<long long>(ms / 3600000),
                static_cast<long long>(ms / 60000 % 60), static_cast<long long>(ms / 1000 % 60),
                static_cast<long long>(ms % 1000));
  return buffer;
}

UtcTime ParseUtc(std::string_view text) {
  const int year = ParseDigits(text, 0, 4);
  Expect(text, 4, '-');
  const int month = ParseDigits(text, 5, 2);
  Expect(text, 7, '-');
  const int day = ParseDigits(text, 8, 2);
  Expect(text, 10, 'T');
  const int hour = ParseDigits(text, 11, 2);
  Expect(text, 13, ':');
  const int minute = ParseDigits(text, 14, 2);
  Expect(text, 16, ':');
  const int second = ParseDigits(text, 17, 2);
  std::size_t at = 19;
  int millis = 0;
  if (at < text.size() && text[at] == '.') {
    ++at;
    int digits = 0;
    while (at < text.size() && text[at] >= '0' && text[at] <= '9' && digits < 3) {
      millis = millis * 10 + (text[at] - '0');
      ++at;
      ++digits;
    }
    if (digits == 0) ThrowBadTime(text);
    for (; digits < 3; ++digits) millis *= 10;
  }
  Expect(text, at, 'Z');
  if (at + 1 != text.size()) ThrowBadTime(text);
  const std::chrono::year_month_day date{std::chrono::year{year},
                                         std::chrono::month{static_cast<unsigned>(month)},
                                         std::chrono::day{static_cast<unsigned>(day)}};
  if (!date.ok() || hour > 23 || minute > 59 || second > 59) ThrowBadTime(text);
  return std::chrono::sys_days{date} + std::chrono::hours{hour} + std::chrono::minutes{minute} +
         std::chrono::seconds{second} + milliseconds{millis};
}

}  // namespace hsc::storage
