#pragma once

// Reading a protocol's JSON fields strictly (protocols/FORMAT.md): JSON pointers, objects whose
// keys are checked, numbers in ranges, identifiers, choices and arrays, each failing with a
// ProtocolError that names the pointer, what was expected and what was found. Internal to
// hsc_protocols: no public header shows a JSON type.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

// Every core enumeration a protocol names, so that ReadCoreEnum sees each one's ToString.
#include "hsc/core/filter/criterion_params.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::protocols::detail {

using Json = nlohmann::json;

/// A JSON pointer token with '~' and '/' escaped (RFC 6901).
std::string EscapeToken(std::string_view token);
/// The pointer to a member or an element of `pointer`.
std::string Child(const std::string& pointer, std::string_view key);
std::string Child(const std::string& pointer, std::size_t index);
/// The shortest text that reads back as `value`.
std::string FormatNumber(double value);
/// A short rendering of a found value for an error message.
std::string Describe(const Json& value);
/// The names separated by ", ".
std::string JoinQuoted(const std::vector<std::string>& names);

/// Where errors are reported: the source (file) name, for every ProtocolError; and whether the
/// text is a study's stored copy, which may use the format's retired spellings.
class Context {
 public:
  explicit Context(std::string source, bool stored_study = false)
      : source_(std::move(source)), stored_study_(stored_study) {}
  [[noreturn]] void Fail(const std::string& pointer, const std::string& message) const {
    throw ProtocolError(source_, pointer, message);
  }
  bool stored_study() const { return stored_study_; }

 private:
  std::string source_;
  bool stored_study_ = false;
};

// An object whose keys are checked against the allowed ones on construction.
class ObjectReader {
 public:
  ObjectReader(const Context& context, const Json& value, std::string pointer,
               std::vector<std::string> allowed)
      : context_(context),
        value_(value),
        pointer_(std::move(pointer)),
        allowed_(std::move(allowed)) {
    if (!value_.is_object()) context_.Fail(pointer_, "expected an object, got " + Describe(value_));
    for (const auto& item : value_.items()) {
      if (std::find(allowed_.begin(), allowed_.end(), item.key()) == allowed_.end()) {
        context_.Fail(Child(pointer_, item.key()),
                      "unknown key; expected one of " + JoinQuoted(allowed_));
      }
    }
  }

  const Json* Optional(const std::string& key) const {
    const auto it = value_.find(key);
    return it == value_.end() ? nullptr : &*it;
  }
  const Json& Required(const std::string& key) const {
    const Json* found = Optional(key);
    if (found == nullptr) context_.Fail(pointer_, "missing required key \"" + key + "\"");
    return *found;
  }
  std::string Pointer(const std::string& key) const { return Child(pointer_, key); }
  const std::string& pointer() const { return pointer_; }
  const Context& context() const { return context_; }

 private:
  const Context& context_;
  const Json& value_;
  std::string pointer_;
  std::vector<std::string> allowed_;
};

// Numeric ranges, rendered into the expectation text.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_inclusive = true;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_inclusive = true;

  bool Contains(double v) const {
    const bool above = lo_inclusive ? v >= lo : v > lo;
    const bool below = hi_inclusive ? v <= hi : v < hi;
    return above && below;
  }
  std::string Text() const {
    const bool has_lo = std::isfinite(lo);
    const bool has_hi = std::isfinite(hi);
    if (has_lo && has_hi) {
      return std::string("in ") + (lo_inclusive ? "[" : "(") + FormatNumber(lo) + ", " +
             FormatNumber(hi) + (hi_inclusive ? "]" : ")");
    }
    if (has_lo) return (lo_inclusive ? ">= " : "> ") + FormatNumber(lo);
    if (has_hi) return (hi_inclusive ? "<= " : "< ") + FormatNumber(hi);
    return "finite";
  }
};

/// (0, ∞) and [0, ∞).
Range Positive();
Range NonNegative();

/// A finite number within `range`; `what` names it in the expectation ("a length (m)").
double ReadNumber(const Context& c, const Json& value, const std::string& pointer,
                  const std::string& what, const Range& range);
/// An integer in [lo, hi] (reals written as such are refused).
int ReadInt(const Context& c, const Json& value, const std::string& pointer,
            const std::string& what, std::int64_t lo, std::int64_t hi);
bool ReadBool(const Context& c, const Json& value, const std::string& pointer);
/// A non-empty string of at most 200 bytes without control characters.
std::string ReadText(const Context& c, const Json& value, const std::string& pointer);
// Identifiers appear in CSV files and stratum keys: a restricted character set.
std::string ReadId(const Context& c, const Json& value, const std::string& pointer);
/// An array of at least `min_size` elements; returns `value`.
const Json& ReadArray(const Context& c, const Json& value, const std::string& pointer,
                      std::size_t min_size, const std::string& what);

/// One of the named choices (the protocol's own enumerations; a core one is ReadCoreEnum's).
template <typename Enum>
Enum ReadChoice(const Context& c, const Json& value, const std::string& pointer,
                const std::vector<std::pair<std::string, Enum>>& choices) {
  std::vector<std::string> names;
  for (const auto& [name, e] : choices) {
    if (value.is_string() && value.get_ref<const std::string&>() == name) return e;
    names.push_back(name);
  }
  c.Fail(pointer, "expected one of " + JoinQuoted(names) + ", got " + Describe(value));
}

/// A core enumeration read by core's own parser (one parser per enumeration, so a protocol file
/// spells it as core and every stored trial's parameters do); `values` are the accepted ones,
/// named by core's ToString in the error: "expected one of paper, physical, got \"papr\"".
template <typename Enum>
Enum ReadCoreEnum(const Context& c, const Json& value, const std::string& pointer,
                  std::initializer_list<Enum> values, Enum (*parse)(std::string_view)) {
  if (value.is_string()) {
    try {
      return parse(value.get_ref<const std::string&>());
    } catch (const std::invalid_argument&) {
      // Named below, with the JSON pointer.
    }
  }
  std::vector<std::string> names;
  for (Enum e : values) names.emplace_back(core::ToString(e));
  c.Fail(pointer, "expected one of " + JoinQuoted(names) + ", got " + Describe(value));
}

/// Reads `key` with `read` into `*out` when the object has it; leaves the default otherwise.
template <typename T, typename Read>
void Optionally(const ObjectReader& object, const std::string& key, T* out, Read read) {
  if (const Json* found = object.Optional(key)) *out = read(*found, object.Pointer(key));
}

}  // namespace hsc::protocols::detail
