#include "hsc/protocols/detail/schedule_sections.hpp"

#include <cstdio>

namespace hsc::protocols::detail {
namespace {

// What a study can mean (FORMAT.md, "Timing"): a trial of at most 10 min, a countdown of at most
// a minute, rests of at most an hour, and a session of at most 8 h in all.
constexpr double kMaxTrialDurationS = 600.0;
constexpr double kMaxCountdownS = 60.0;
constexpr double kMaxRestS = 3600.0;
constexpr double kMaxSessionS = 8.0 * 3600.0;
constexpr int kMaxTrialsPerSet = 1000;

}  // namespace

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

}  // namespace hsc::protocols::detail
