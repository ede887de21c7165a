#include "hsc/protocols/protocol_loader.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>

#include "hsc/protocols/text_file.hpp"

namespace hsc::protocols {

ProtocolError::ProtocolError(std::string source, std::string pointer, std::string message)
    : std::runtime_error(source + ": " + (pointer.empty() ? std::string("(document)") : pointer) +
                         ": " + message),
      source_(std::move(source)),
      pointer_(std::move(pointer)),
      message_(std::move(message)) {}

namespace {

using Json = nlohmann::json;

constexpr const char* kFormat = "hsc-protocol/1";
constexpr int kMaxDepth = 32;
constexpr std::size_t kMaxFileBytes = 1 << 20;
constexpr std::int64_t kMaxStrata = 1000;
// What a study can mean (FORMAT.md, "Timing"): a trial of at most 10 min, a countdown of at most
// a minute, rests of at most an hour, and a session of at most 8 h in all.
constexpr double kMaxTrialDurationS = 600.0;
constexpr double kMaxCountdownS = 60.0;
constexpr double kMaxRestS = 3600.0;
constexpr double kMaxSessionS = 8.0 * 3600.0;
constexpr int kMaxTrialsPerSet = 1000;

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

class Context {
 public:
  explicit Context(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void Fail(const std::string& pointer, const std::string& message) const {
    throw ProtocolError(source_, pointer, message);
  }

 private:
  std::string source_;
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

// A core enumeration read by core's own parser (one parser per enumeration); `values` are the
// accepted ones, named by core's ToString in the error.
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

template <typename T, typename Read>
void Optionally(const ObjectReader& object, const std::string& key, T* out, Read read) {
  if (const Json* found = object.Optional(key)) *out = read(*found, object.Pointer(key));
}

// --- sections ---------------------------------------------------------------------------------

Timing ReadTiming(const Context& c, const Json& value, const std::string& pointer) {
  const ObjectReader o(
      c, value, pointer,
      {"trial_duration_s", "countdown_s", "rest_between_trials_s", "rest_between_sets_s"});
  const auto seconds = [&](const std::string& key, double most_s) {
    return ReadNumber(c, o.Required(key), o.Pointer(key), "a number of seconds",
                      Range{0.0, false, most_s, true});
  };
  Timing t;
  t.trial_duration_s = seconds("trial_duration_s", kMaxTrialDurationS);
  t.countdown_s = seconds("countdown_s", kMaxCountdownS);
  t.rest_between_trials_s = seconds("rest_between_trials_s", kMaxRestS);
  t.rest_between_sets_s = seconds("rest_between_sets_s", kMaxRestS);
  return t;
}

// A session a participant can sit through: its trials, countdowns and rests together.
void CheckSessionLengths(const Context& c, const Protocol& p) {
  for (std::size_t i = 0; i < p.sessions.size(); ++i) {
    const SessionSpec& s = p.sessions[i];
    double total_s = 0.0;
    for (std::size_t k = 0; k < s.sets.size(); ++k) {
      const double trials = s.sets[k].trials;
      total_s += trials * (p.timing.countdown_s + p.timing.trial_duration_s) +
                 (trials - 1.0) * p.timing.rest_between_trials_s;
      if (k + 1 < s.sets.size()) total_s += p.timing.rest_between_sets_s;
    }
    if (total_s > kMaxSessionS) {
      char hours[32];
      std::snprintf(hours, sizeof hours, "%.1f", total_s / 3600.0);
      c.Fail(Child("/sessions", i), "expected a session of at most " +
                                        FormatNumber(kMaxSessionS / 3600.0) +
                                        " h of trials, countdowns and rests, got " + hours +
                                        " h (shorten /timing or the sets' trial counts)");
    }
  }
}

std::vector<Group> ReadGroups(const Context& c, const Json& value, const std::string& pointer) {
  ReadArray(c, value, pointer, 2, "groups");
  std::vector<Group> groups;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const ObjectReader o(c, value[i], Child(pointer, i), {"id", "name", "ratio", "target"});
    Group g;
    g.id = ReadId(c, o.Required("id"), o.Pointer("id"));
    for (const Group& other : groups) {
      if (other.id == g.id)
        c.Fail(o.Pointer("id"), "expected a unique group id, got \"" + g.id + "\" twice");
    }
    g.name = ReadText(c, o.Required("name"), o.Pointer("name"));
    g.ratio = ReadInt(c, o.Required("ratio"), o.Pointer("ratio"), "a ratio weight", 1, 1000);
    g.target = ReadInt(c, o.Required("target"), o.Pointer("target"),
                       "a recruitment target (participants)", 1, 100000);
    groups.push_back(std::move(g));
  }
  return groups;
}

std::vector<SessionSpec> ReadSessions(const Context& c, const Json& value,
                                      const std::string& pointer) {
  ReadArray(c, value, pointer, 1, "sessions");
  std::vector<SessionSpec> sessions;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const ObjectReader o(c, value[i], Child(pointer, i), {"id", "day_offset", "window", "sets"});
    SessionSpec s;
    s.id = ReadId(c, o.Required("id"), o.Pointer("id"));
    for (const SessionSpec& other : sessions) {
      if (other.id == s.id)
        c.Fail(o.Pointer("id"), "expected a unique session id, got \"" + s.id + "\" twice");
    }
    s.day_offset = ReadInt(c, o.Required("day_offset"), o.Pointer("day_offset"),
                           "a day after the first session", 0, 3650);
    s.earliest_day = s.day_offset;
    s.latest_day = s.day_offset;
    if (const Json* window = o.Optional("window")) {
      const ObjectReader w(c, *window, o.Pointer("window"), {"earliest_day", "latest_day"});
      s.earliest_day = ReadInt(c, w.Required("earliest_day"), w.Pointer("earliest_day"),
                               "a day after the first session", 0, 3650);
      s.latest_day = ReadInt(c, w.Required("latest_day"), w.Pointer("latest_day"),
                             "a day after the first session", 0, 3650);
      if (s.latest_day < s.earliest_day) {
        c.Fail(w.Pointer("latest_day"),
               "expected a day >= earliest_day (" + std::to_string(s.earliest_day) +
                   "): the window ends before it starts, got " + std::to_string(s.latest_day));
      }
    }
    if (i == 0) {
      if (s.day_offset != 0) {
        c.Fail(o.Pointer("day_offset"),
               "expected 0 (the first session defines day 0), got " + std::to_string(s.day_offset));
      }
      if (s.earliest_day != 0 || s.latest_day != 0) {
        c.Fail(o.Pointer("window"), "expected the window [0, 0] for the first session, got [" +
                                        std::to_string(s.earliest_day) + ", " +
                                        std::to_string(s.latest_day) + "]");
      }
    } else {
      if (s.day_offset < s.earliest_day || s.day_offset > s.latest_day) {
        c.Fail(o.Pointer("day_offset"),
               "expected a day within the window [" + std::to_string(s.earliest_day) + ", " +
                   std::to_string(s.latest_day) + "], got " + std::to_string(s.day_offset));
      }
      const int previous_end = sessions.back().latest_day;
      if (s.earliest_day <= previous_end) {
        c.Fail(o.Pointer(o.Optional("window") != nullptr ? "window" : "day_offset"),
               "expected a window starting after the previous session's (which ends on day " +
                   std::to_string(previous_end) + "), got one starting on day " +
                   std::to_string(s.earliest_day));
      }
    }
    const Json& sets = ReadArray(c, o.Required("sets"), o.Pointer("sets"), 1, "sets");
    for (std::size_t k = 0; k < sets.size(); ++k) {
      const ObjectReader so(c, sets[k], Child(o.Pointer("sets"), k), {"id", "trials"});
      SetSpec set;
      set.id = ReadId(c, so.Required("id"), so.Pointer("id"));
      for (const SetSpec& other : s.sets) {
        if (other.id == set.id) {
          c.Fail(so.Pointer("id"),
                 "expected a set id unique within its session, got \"" + set.id + "\" twice");
        }
      }
      set.trials = ReadInt(c, so.Required("trials"), so.Pointer("trials"), "a number of trials", 1,
                           kMaxTrialsPerSet);
      s.sets.push_back(std::move(set));
    }
    sessions.push_back(std::move(s));
  }
  return sessions;
}

CriterionSettings ReadCriterion(const Context& c, const Json& value, const std::string& pointer,
                                bool shadow) {
  if (!value.is_object()) c.Fail(pointer, "expected an object, got " + Describe(value));
  const auto type_it = value.find("type");
  if (type_it == value.end()) c.Fail(pointer, "missing required key \"type\"");
  CriterionSettings criterion;
  criterion.type = ReadChoice<CriterionType>(c, *type_it, Child(pointer, "type"),
                                             {{"none", CriterionType::kNone},
                                              {"mig", CriterionType::kMig},
                                              {"ocip", CriterionType::kOcip}});
  switch (criterion.type) {
    case CriterionType::kNone: {
      if (shadow) {
        c.Fail(Child(pointer, "type"),
               "expected a criterion to evaluate (\"mig\" or \"ocip\"), got \"none\"");
      }
      const ObjectReader o(c, value, pointer, {"type"});
      break;
    }
    case CriterionType::kMig: {
      const ObjectReader o(c, value, pointer, {"type", "nominal"});
      Optionally(o, "nominal", &criterion.mig.nominal, [&](const Json& v, const std::string& p) {
        return ReadChoice<MigNominal>(
            c, v, p, {{"zero", MigNominal::kZero}, {"controller", MigNominal::kController}});
      });
      break;
    }
    case CriterionType::kOcip: {
      const ObjectReader o(c, value, pointer, {"type", "gamma_rad", "indifference_deadband_mps2"});
      Optionally(
          o, "gamma_rad", &criterion.ocip.gamma_rad, [&](const Json& v, const std::string& p) {
            return ReadNumber(c, v, p, "an angle (rad)", Range{0.0, false, std::numbers::pi, true});
          });
      if (const Json* band = o.Optional("indifference_deadband_mps2")) {
        criterion.ocip.indifference_deadband_mps2 =
            ReadNumber(c, *band, o.Pointer("indifference_deadband_mps2"), "an acceleration (m/s^2)",
                       Positive());
      }
      break;
    }
  }
  return criterion;
}

std::vector<AssistanceEntry> ReadAssistance(const Context& c, const Json& value,
                                            const std::string& pointer,
                                            const std::vector<Group>& groups,
                                            const std::vector<SessionSpec>& sessions) {
  ReadArray(c, value, pointer, 0, "assistance entries");
  std::vector<AssistanceEntry> entries;
  std::map<std::string, std::string> seen;  // "group/session/set" -> pointer of its entry
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string entry_pointer = Child(pointer, i);
    const ObjectReader o(c, value[i], entry_pointer,
                         {"group", "session", "set", "criterion", "shadow"});
    AssistanceEntry e;
    e.group_id = ReadId(c, o.Required("group"), o.Pointer("group"));
    std::vector<std::string> names;
    for (const Group& g : groups) names.push_back(g.id);
    if (std::find(names.begin(), names.end(), e.group_id) == names.end()) {
      c.Fail(o.Pointer("group"), "expected a group of this protocol (one of " + JoinQuoted(names) +
                                     "), got \"" + e.group_id + "\"");
    }
    e.session_id = ReadId(c, o.Required("session"), o.Pointer("session"));
    const SessionSpec* session = nullptr;
    names.clear();
    for (const SessionSpec& s : sessions) {
      names.push_back(s.id);
      if (s.id == e.session_id) session = &s;
    }
    if (session == nullptr) {
      c.Fail(o.Pointer("session"), "expected a session of this protocol (one of " +
                                       JoinQuoted(names) + "), got \"" + e.session_id + "\"");
    }
    e.set_id = ReadId(c, o.Required("set"), o.Pointer("set"));
    names.clear();
    bool set_found = false;
    for (const SetSpec& s : session->sets) {
      names.push_back(s.id);
      set_found = set_found || s.id == e.set_id;
    }
    if (!set_found) {
      c.Fail(o.Pointer("set"), "expected a set of session " + e.session_id + " (one of " +
                                   JoinQuoted(names) + "), got \"" + e.set_id + "\"");
    }
    e.assistance.criterion =
        ReadCriterion(c, o.Required("criterion"), o.Pointer("criterion"), false);
    if (const Json* shadow = o.Optional("shadow")) {
      e.assistance.shadow = ReadCriterion(c, *shadow, o.Pointer("shadow"), true);
    }
    const std::string key = e.group_id + "/" + e.session_id + "/" + e.set_id;
    const auto [it, inserted] = seen.emplace(key, entry_pointer);
    if (!inserted) {
      c.Fail(entry_pointer, "expected one entry per (group, session, set); " + key +
                                " is already given by " + it->second);
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

std::vector<StratificationFactor> ReadStratification(const Context& c, const Json& value,
                                                     const std::string& pointer) {
  ReadArray(c, value, pointer, 0, "stratification factors");
  std::vector<StratificationFactor> factors;
  std::int64_t strata = 1;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const ObjectReader o(c, value[i], Child(pointer, i), {"id", "levels"});
    StratificationFactor f;
    f.id = ReadId(c, o.Required("id"), o.Pointer("id"));
    for (const StratificationFactor& other : factors) {
      if (other.id == f.id)
        c.Fail(o.Pointer("id"), "expected a unique factor id, got \"" + f.id + "\" twice");
    }
    const Json& levels = ReadArray(c, o.Required("levels"), o.Pointer("levels"), 2, "levels");
    for (std::size_t k = 0; k < levels.size(); ++k) {
      const std::string level = ReadId(c, levels[k], Child(o.Pointer("levels"), k));
      if (std::find(f.levels.begin(), f.levels.end(), level) != f.levels.end()) {
        c.Fail(Child(o.Pointer("levels"), k),
               "expected a unique level, got \"" + level + "\" twice");
      }
      f.levels.push_back(level);
    }
    strata *= static_cast<std::int64_t>(f.levels.size());
    if (strata > kMaxStrata) {
      c.Fail(pointer, "expected at most " + std::to_string(kMaxStrata) +
                          " strata (combinations of levels), got more");
    }
    factors.push_back(std::move(f));
  }
  return factors;
}

EligibilityCriteria ReadEligibility(const Context& c, const Json& value,
                                    const std::string& pointer) {
  const ObjectReader o(c, value, pointer,
                       {"age_min_years", "age_max_years", "dominant_hand",
                        "exclude_upper_limb_impairment", "exclude_cognitive_impairment"});
  EligibilityCriteria e;
  const auto age = [&](const Json& v, const std::string& p) {
    return ReadInt(c, v, p, "an age (years)", 0, 150);
  };
  Optionally(o, "age_min_years", &e.age_min_years, age);
  Optionally(o, "age_max_years", &e.age_max_years, age);
  if (e.age_max_years < e.age_min_years) {
    c.Fail(o.Pointer("age_max_years"), "expected an age >= age_min_years (" +
                                           std::to_string(e.age_min_years) + "), got " +
                                           std::to_string(e.age_max_years));
  }
  Optionally(o, "dominant_hand", &e.dominant_hand, [&](const Json& v, const std::string& p) {
    return ReadChoice<HandRequirement>(c, v, p,
                                       {{"right", HandRequirement::kRight},
                                        {"left", HandRequirement::kLeft},
                                        {"any", HandRequirement::kAny}});
  });
  const auto flag = [&](const Json& v, const std::string& p) { return ReadBool(c, v, p); };
  Optionally(o, "exclude_upper_limb_impairment", &e.exclude_upper_limb_impairment, flag);
  Optionally(o, "exclude_cognitive_impairment", &e.exclude_cognitive_impairment, flag);
  return e;
}

TaskSettings ReadTask(const Context& c, const Json& value, const std::string& pointer) {
  const ObjectReader o(c, value, pointer,
                       {"coupling", "gravity_mps2", "length_m", "mass_kg", "damping", "u_sat_mps2",
                        "initial_theta_rad", "track_half_length_m", "cart_per_arm"});
  TaskSettings t;
  Optionally(o, "coupling", &t.model.coupling, [&](const Json& v, const std::string& p) {
    return ReadCoreEnum(c, v, p, {core::Coupling::kPaper, core::Coupling::kPhysical},
                        &core::ParseCoupling);
  });
  const auto number = [&](const std::string& what, Range range) {
    return [&c, what, range](const Json& v, const std::string& p) {
      return ReadNumber(c, v, p, what, range);
    };
  };
  Optionally(o, "gravity_mps2", &t.model.gravity_mps2,
             number("an acceleration (m/s^2)", Positive()));
  Optionally(o, "length_m", &t.model.length_m, number("a length (m)", Positive()));
  Optionally(o, "mass_kg", &t.model.mass_kg, number("a mass (kg)", Positive()));
  Optionally(o, "damping", &t.model.damping, number("a damping (N m s/rad)", NonNegative()));
  Optionally(o, "u_sat_mps2", &t.model.u_sat_mps2, number("an acceleration (m/s^2)", Positive()));
  Optionally(o, "initial_theta_rad", &t.initial_theta_rad,
             number("an angle (rad)", Range{-std::numbers::pi, false, std::numbers::pi, true}));
  Optionally(o, "track_half_length_m", &t.track_half_length_m, number("a length (m)", Positive()));
  Optionally(o, "cart_per_arm", &t.cart_per_arm, number("a scale (m/m)", Positive()));
  return t;
}

ControllerSettings ReadController(const Context& c, const Json& value, const std::string& pointer) {
  const ObjectReader o(c, value, pointer, {"filter_period_s", "sac", "lqr_handover"});
  ControllerSettings s;
  const auto number = [&](const std::string& what, Range range) {
    return [&c, what, range](const Json& v, const std::string& p) {
      return ReadNumber(c, v, p, what, range);
    };
  };
  Optionally(o, "filter_period_s", &s.filter_period_s,
             number("a period (s)", Range{0.0, false, 1.0, true}));
  if (const Json* sac = o.Optional("sac")) {
    const ObjectReader so(
        c, *sac, o.Pointer("sac"),
        {"horizon_s", "gamma", "beta", "lambda0_s", "omega", "k_max", "q_diag", "r"});
    SacSettings& a = s.sac;
    Optionally(so, "horizon_s", &a.horizon_s,
               number("a horizon (s)", Range{s.filter_period_s, true, 60.0, true}));
    Optionally(
        so, "gamma", &a.gamma,
        number("a number", Range{-std::numeric_limits<double>::infinity(), true, 0.0, false}));
    Optionally(so, "beta", &a.beta, number("an exponent", Positive()));
    Optionally(so, "lambda0_s", &a.lambda0_s,
               number("a duration (s)", Range{0.0, false, 60.0, true}));
    Optionally(so, "omega", &a.omega, number("a factor", Range{0.0, false, 1.0, false}));
    Optionally(so, "k_max", &a.k_max, [&](const Json& v, const std::string& p) {
      return ReadInt(c, v, p, "a line-search step count", 0, 30);
    });
    if (const Json* q = so.Optional("q_diag")) {
      const std::string p = so.Pointer("q_diag");
      if (!q->is_array() || q->size() != 4) {
        c.Fail(p, "expected an array of 4 weights >= 0 (theta, theta_dot, x_c, x_c_dot), got " +
                      (q->is_array() ? std::to_string(q->size()) + " elements" : Describe(*q)));
      }
      for (std::size_t i = 0; i < 4; ++i) {
        a.q_diag[i] = ReadNumber(c, (*q)[i], Child(p, i), "a weight", NonNegative());
      }
    }
    Optionally(so, "r", &a.r, number("a weight", Positive()));
  }
  if (const Json* lqr = o.Optional("lqr_handover")) {
    const ObjectReader lo(c, *lqr, o.Pointer("lqr_handover"),
                          {"enter_abs_theta_rad", "enter_abs_theta_dot_radps", "exit_abs_theta_rad",
                           "exit_abs_theta_dot_radps"});
    LqrHandoverSettings& h = s.lqr_handover;
    Optionally(lo, "enter_abs_theta_rad", &h.enter_abs_theta_rad,
               number("an angle (rad)", Positive()));
    Optionally(lo, "enter_abs_theta_dot_radps", &h.enter_abs_theta_dot_radps,
               number("a rate (rad/s)", Positive()));
    Optionally(lo, "exit_abs_theta_rad", &h.exit_abs_theta_rad,
               number("an angle (rad)", Positive()));
    Optionally(lo, "exit_abs_theta_dot_radps", &h.exit_abs_theta_dot_radps,
               number("a rate (rad/s)", Positive()));
    if (h.exit_abs_theta_rad < h.enter_abs_theta_rad) {
      c.Fail(lo.Pointer("exit_abs_theta_rad"),
             "expected an angle >= enter_abs_theta_rad (" + FormatNumber(h.enter_abs_theta_rad) +
                 ") for hysteresis, got " + FormatNumber(h.exit_abs_theta_rad));
    }
    if (h.exit_abs_theta_dot_radps < h.enter_abs_theta_dot_radps) {
      c.Fail(lo.Pointer("exit_abs_theta_dot_radps"),
             "expected a rate >= enter_abs_theta_dot_radps (" +
                 FormatNumber(h.enter_abs_theta_dot_radps) + ") for hysteresis, got " +
                 FormatNumber(h.exit_abs_theta_dot_radps));
    }
  }
  return s;
}

MetricSettings ReadMetrics(const Context& c, const Json& value, const std::string& pointer) {
  const ObjectReader o(c, value, pointer,
                       {"success_region", "ergodic", "pra_deadband_mps2", "rms_variant"});
  MetricSettings m;
  if (const Json* region = o.Optional("success_region")) {
    const ObjectReader r(c, *region, o.Pointer("success_region"),
                         {"abs_theta_rad", "abs_theta_dot_radps"});
    Optionally(
        r, "abs_theta_rad", &m.region_abs_theta_rad, [&](const Json& v, const std::string& p) {
          return ReadNumber(c, v, p, "an angle (rad)", Range{0.0, false, std::numbers::pi, true});
        });
    Optionally(r, "abs_theta_dot_radps", &m.region_abs_theta_dot_radps,
               [&](const Json& v, const std::string& p) {
                 return ReadNumber(c, v, p, "a rate (rad/s)", Positive());
               });
  }
  if (const Json* ergodic = o.Optional("ergodic")) {
    const ObjectReader e(c, *ergodic, o.Pointer("ergodic"), {"k", "theta_dot_limit_radps"});
    Optionally(e, "k", &m.ergodic_k, [&](const Json& v, const std::string& p) {
      return ReadInt(c, v, p, "a basis size K", 1, 64);
    });
    Optionally(e, "theta_dot_limit_radps", &m.ergodic_theta_dot_limit_radps,
               [&](const Json& v, const std::string& p) {
                 return ReadNumber(c, v, p, "a rate (rad/s)", Positive());
               });
  }
  Optionally(o, "pra_deadband_mps2", &m.pra_deadband_mps2,
             [&](const Json& v, const std::string& p) {
               return ReadNumber(c, v, p, "an acceleration (m/s^2)", NonNegative());
             });
  Optionally(o, "rms_variant", &m.rms_variant, [&](const Json& v, const std::string& p) {
    return ReadChoice<RmsVariant>(
        c, v, p, {{"angle", RmsVariant::kAngle}, {"full_state", RmsVariant::kFullState}});
  });
  return m;
}

// --- parsing with duplicate-key and depth checks ------------------------------------------------

struct Frame {
  bool is_object = false;
  std::set<std::string> keys;
  std::string key;
  long index = -1;
};

std::string FramesPointer(const std::vector<Frame>& frames, std::size_t count) {
  std::string pointer;
  for (std::size_t i = 0; i < count; ++i) {
    pointer +=
        "/" + (frames[i].is_object ? EscapeToken(frames[i].key) : std::to_string(frames[i].index));
  }
  return pointer;
}

std::pair<std::size_t, std::size_t> LineColumn(std::string_view text, std::size_t byte) {
  std::size_t line = 1;
  std::size_t column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

Json ParseJson(const Context& c, std::string_view text) {
  if (const auto problem = ImportedTextProblem(text)) c.Fail("", *problem);
  std::vector<Frame> frames;
  const Json::parser_callback_t callback = [&](int depth, Json::parse_event_t event, Json& parsed) {
    if (depth > kMaxDepth)
      c.Fail(FramesPointer(frames, frames.size()), "expected nesting at most 32 deep");
    const bool starts_value = event == Json::parse_event_t::object_start ||
                              event == Json::parse_event_t::array_start ||
                              event == Json::parse_event_t::value;
    if (starts_value && !frames.empty() && !frames.back().is_object) ++frames.back().index;
    switch (event) {
      case Json::parse_event_t::object_start:
        frames.push_back(Frame{true, {}, {}, -1});
        break;
      case Json::parse_event_t::array_start:
        frames.push_back(Frame{false, {}, {}, -1});
        break;
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        if (!frames.empty()) frames.pop_back();
        break;
      case Json::parse_event_t::key: {
        Frame& top = frames.back();
        const std::string key = parsed.get<std::string>();
        if (!top.keys.insert(key).second) {
          c.Fail(FramesPointer(frames, frames.size() - 1) + "/" + EscapeToken(key),
                 "expected each key once in an object, got \"" + key + "\" twice");
        }
        top.key = key;
        break;
      }
      case Json::parse_event_t::value:
        break;
    }
    return true;
  };
  try {
    return Json::parse(text.begin(), text.end(), callback, true, false);
  } catch (const Json::parse_error& e) {
    const auto [line, column] = LineColumn(text, e.byte == 0 ? 0 : e.byte - 1);
    c.Fail("", "expected valid JSON; syntax error at line " + std::to_string(line) + ", column " +
                   std::to_string(column));
  } catch (const Json::out_of_range&) {
    // A number beyond double range; the frames still say where it was.
    if (!frames.empty() && !frames.back().is_object) ++frames.back().index;
    c.Fail(FramesPointer(frames, frames.size()),
           "expected a number within the range of a double, got one too large");
  } catch (const Json::exception& e) {
    c.Fail("", std::string("expected valid JSON; ") + e.what());
  }
}

}  // namespace

Protocol ParseProtocol(std::string_view json_text, const std::string& source) {
  const Context c(source);
  const Json document = ParseJson(c, json_text);
  const ObjectReader o(
      c, document, "",
      {"format", "id", "name", "version", "consent_form_version", "unblind_operator",
       "trained_limb", "groups", "sessions", "timing", "assistance", "stratification",
       "eligibility", "task", "controller", "metrics"});
  const Json& format = o.Required("format");
  if (!format.is_string() || format.get_ref<const std::string&>() != kFormat) {
    c.Fail(o.Pointer("format"),
           std::string("expected \"") + kFormat + "\", got " + Describe(format));
  }
  Protocol p;
  p.id = ReadId(c, o.Required("id"), o.Pointer("id"));
  p.name = ReadText(c, o.Required("name"), o.Pointer("name"));
  p.version = ReadText(c, o.Required("version"), o.Pointer("version"));
  p.consent_form_version =
      ReadText(c, o.Required("consent_form_version"), o.Pointer("consent_form_version"));
  Optionally(o, "unblind_operator", &p.unblind_operator,
             [&](const Json& v, const std::string& ptr) { return ReadBool(c, v, ptr); });
  Optionally(o, "trained_limb", &p.trained_limb, [&](const Json& v, const std::string& ptr) {
    return ReadChoice<Hand>(c, v, ptr, {{"left", Hand::kLeft}, {"right", Hand::kRight}});
  });
  p.groups = ReadGroups(c, o.Required("groups"), o.Pointer("groups"));
  p.sessions = ReadSessions(c, o.Required("sessions"), o.Pointer("sessions"));
  p.timing = ReadTiming(c, o.Required("timing"), o.Pointer("timing"));
  if (const Json* assistance = o.Optional("assistance")) {
    p.assistance = ReadAssistance(c, *assistance, o.Pointer("assistance"), p.groups, p.sessions);
  }
  if (const Json* strata = o.Optional("stratification")) {
    p.stratification = ReadStratification(c, *strata, o.Pointer("stratification"));
  }
  if (const Json* e = o.Optional("eligibility")) {
    p.eligibility = ReadEligibility(c, *e, o.Pointer("eligibility"));
  }
  if (const Json* t = o.Optional("task")) p.task = ReadTask(c, *t, o.Pointer("task"));
  if (const Json* k = o.Optional("controller"))
    p.controller = ReadController(c, *k, o.Pointer("controller"));
  if (const Json* m = o.Optional("metrics")) p.metrics = ReadMetrics(c, *m, o.Pointer("metrics"));
  CheckSessionLengths(c, p);
  return p;
}

Protocol LoadProtocolFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ProtocolError(path, "", std::string("expected a readable file: ") + std::strerror(errno));
  std::string text;
  char buffer[4096];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes) {
      throw ProtocolError(path, "", "expected a file of at most 1 MiB");
    }
  }
  if (in.bad()) throw ProtocolError(path, "", "expected a readable file: read failed");
  return ParseProtocol(text, path);
}

}  // namespace hsc::protocols
