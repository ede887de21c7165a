#include "hsc/base/utc_time.hpp"

#include <cstdio>
#include <stdexcept>

namespace hsc::base {

namespace {

using std::chrono::days;
using std::chrono::milliseconds;

[[noreturn]] void ThrowBadTime(std::string_view text) {
  throw std::invalid_argument("time \"" + std::string(text) +
                              "\" is not ISO 8601 UTC; expected YYYY-MM-DDTHH:MM:SS[.sss]Z");
}

[[noreturn]] void ThrowBadDate(std::string_view text) {
  throw std::invalid_argument("date \"" + std::string(text) +
                              "\": expected a calendar date YYYY-MM-DD");
}

// The `count` decimal digits of `text` at `at`; nothing when they are not all there.
bool Digits(std::string_view text, std::size_t at, std::size_t count, int* value) {
  if (at + count > text.size()) return false;
  *value = 0;
  for (std::size_t i = at; i < at + count; ++i) {
    if (text[i] < '0' || text[i] > '9') return false;
    *value = *value * 10 + (text[i] - '0');
  }
  return true;
}

// "YYYY-MM-DD" at the start of `text` as a calendar date; false when it is not one.
bool ParseDatePart(std::string_view text, std::chrono::year_month_day* date) {
  int year = 0;
  int month = 0;
  int day = 0;
  if (!Digits(text, 0, 4, &year) || text.size() < 5 || text[4] != '-' ||
      !Digits(text, 5, 2, &month) || text.size() < 8 || text[7] != '-' ||
      !Digits(text, 8, 2, &day)) {
    return false;
  }
  *date = std::chrono::year_month_day{std::chrono::year{year},
                                      std::chrono::month{static_cast<unsigned>(month)},
                                      std::chrono::day{static_cast<unsigned>(day)}};
  return date->ok();
}

void Expect(std::string_view text, std::size_t at, char c) {
  if (at >= text.size() || text[at] != c) ThrowBadTime(text);
}

int ParseTimeDigits(std::string_view text, std::size_t at, std::size_t count) {
  int value = 0;
  if (!Digits(text, at, count, &value)) ThrowBadTime(text);
  return value;
}

}  // namespace

UtcTime NowUtc() {
  return std::chrono::floor<milliseconds>(std::chrono::system_clock::now());
}

std::string FormatUtc(UtcTime time) {
  const auto day = std::chrono::floor<days>(time);
  const auto ms = (time - day).count();
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%sT%02lld:%02lld:%02lld.%03lldZ", FormatDate(day).c_str(),
                static_cast<long long>(ms / 3600000), static_cast<long long>(ms / 60000 % 60),
                static_cast<long long>(ms / 1000 % 60), static_cast<long long>(ms % 1000));
  return buffer;
}

UtcTime ParseUtc(std::string_view text) {
  std::chrono::year_month_day date;
  if (!ParseDatePart(text, &date)) ThrowBadTime(text);
  Expect(text, 10, 'T');
  const int hour = ParseTimeDigits(text, 11, 2);
  Expect(text, 13, ':');
  const int minute = ParseTimeDigits(text, 14, 2);
  Expect(text, 16, ':');
  const int second = ParseTimeDigits(text, 17, 2);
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
  if (hour > 23 || minute > 59 || second > 59) ThrowBadTime(text);
  return std::chrono::sys_days{date} + std::chrono::hours{hour} + std::chrono::minutes{minute} +
         std::chrono::seconds{second} + milliseconds{millis};
}

Date ParseDate(std::string_view text) {
  std::chrono::year_month_day date;
  if (text.size() != 10 || !ParseDatePart(text, &date) || date.year() < std::chrono::year{1900}) {
    ThrowBadDate(text);
  }
  return Date{date};
}

std::string FormatDate(Date date) {
  const std::chrono::year_month_day ymd{date};
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%04d-%02u-%02u", static_cast<int>(ymd.year()),
                static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()));
  return buffer;
}

}  // namespace hsc::base
