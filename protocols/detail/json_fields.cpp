#include "hsc/protocols/detail/json_fields.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace hsc::protocols::detail {

std::string EscapeToken(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Child(const std::string& pointer, std::string_view key) {
  return pointer + "/" + EscapeToken(key);
}
std::string Child(const std::string& pointer, std::size_t index) {
  return pointer + "/" + std::to_string(index);
}

std::string FormatNumber(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

// A short rendering of a found value for an error message.
std::string Describe(const Json& value) {
  switch (value.type()) {
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case Json::value_t::string: {
      std::string text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
      if (text.size() > 48) {
        text.resize(44);
        text += "...\"";
      }
      return text;
    }
    default:
      return value.dump();
  }
}

std::string JoinQuoted(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    out += names[i];
  }
  return out;
}

Range Positive() {
  return Range{0.0, false};
}
Range NonNegative() {
  return Range{0.0, true};
}

double ReadNumber(const Context& c, const Json& value, const std::string& pointer,
                  const std::string& what, const Range& range) {
  if (!value.is_number()) {
    c.Fail(pointer, "expected " + what + " " + range.Text() + ", got " + Describe(value));
  }
  const double v = value.get<double>();
  if (!std::isfinite(v) || !range.Contains(v)) {
    c.Fail(pointer, "expected " + what + " " + range.Text() + ", got " + Describe(value));
  }
  return v;
}

int ReadInt(const Context& c, const Json& value, const std::string& pointer,
            const std::string& what, std::int64_t lo, std::int64_t hi) {
  const std::string expected = "expected " + what + " in [" + std::to_string(lo) + ", " +
                               std::to_string(hi) + "], got " + Describe(value);
  if (value.is_number_unsigned()) {
    const auto v = value.get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(hi) || static_cast<std::int64_t>(v) < lo) {
      c.Fail(pointer, expected);
    }
    return static_cast<int>(v);
  }
  if (!value.is_number_integer()) c.Fail(pointer, expected);
  const auto v = value.get<std::int64_t>();
  if (v < lo || v > hi) c.Fail(pointer, expected);
  return static_cast<int>(v);
}

bool ReadBool(const Context& c, const Json& value, const std::string& pointer) {
  if (!value.is_boolean()) c.Fail(pointer, "expected true or false, got " + Describe(value));
  return value.get<bool>();
}

std::string ReadText(const Context& c, const Json& value, const std::string& pointer) {
  if (!value.is_string() || value.get_ref<const std::string&>().empty()) {
    c.Fail(pointer, "expected a non-empty string, got " + Describe(value));
  }
  const std::string& text = value.get_ref<const std::string&>();
  if (text.size() > 200) c.Fail(pointer, "expected a string of at most 200 bytes");
  for (unsigned char ch : text) {
    if (ch < 0x20 || ch == 0x7f) {
      c.Fail(pointer, "expected a string without control characters, got " + Describe(value));
    }
  }
  return text;
}

// Identifiers appear in CSV files and stratum keys: a restricted character set.
std::string ReadId(const Context& c, const Json& value, const std::string& pointer) {
  const std::string expected =
      "expected an identifier (1-64 letters, digits, '_', '-' or '.'), got " + Describe(value);
  if (!value.is_string()) c.Fail(pointer, expected);
  const std::string& text = value.get_ref<const std::string&>();
  if (text.empty() || text.size() > 64) c.Fail(pointer, expected);
  for (char ch : text) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '.';
    if (!ok) c.Fail(pointer, expected);
  }
  return text;
}

const Json& ReadArray(const Context& c, const Json& value, const std::string& pointer,
                      std::size_t min_size, const std::string& what) {
  if (!value.is_array())
    c.Fail(pointer, "expected an array of " + what + ", got " + Describe(value));
  if (value.size() < min_size) {
    if (min_size == 1)
      c.Fail(pointer, "expected a non-empty array of " + what + ", got an empty array");
    c.Fail(pointer, "expected at least " + std::to_string(min_size) + " " + what + ", got " +
                        std::to_string(value.size()));
  }
  return value;
}

}  // namespace hsc::protocols::detail
