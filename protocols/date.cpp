#include "hsc/protocols/date.hpp"

#include <cstdio>
#include <stdexcept>

namespace hsc::protocols {

Date ParseDate(std::string_view text) {
  const auto fail = [&]() {
    throw std::invalid_argument("date \"" + std::string(text) +
                                "\": expected a calendar date YYYY-MM-DD");
  };
  if (text.size() != 10 || text[4] != '-' || text[7] != '-') fail();
  int fields[3] = {0, 0, 0};
  const std::size_t starts[3] = {0, 5, 8};
  const std::size_t lengths[3] = {4, 2, 2};
  for (int f = 0; f < 3; ++f) {
    for (std::size_t i = 0; i < lengths[f]; ++i) {
      const char ch = text[starts[f] + i];
      if (ch < '0' || ch > '9') fail();
      fields[f] = fields[f] * 10 + (ch - '0');
    }
  }
  const std::chrono::year_month_day ymd{std::chrono::year{fields[0]},
                                        std::chrono::month{static_cast<unsigned>(fields[1])},
                                        std::chrono::day{static_cast<unsigned>(fields[2])}};
  if (fields[0] < 1900 || !ymd.ok()) fail();
  return Date{ymd};
}

std::string FormatDate(Date date) {
  const std::chrono::year_month_day ymd{date};
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%04d-%02u-%02u", static_cast<int>(ymd.year()),
                static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()));
  return buffer;
}

}  // namespace hsc::protocols
