#include "hsc/protocols/detail/study_sections.hpp"

#include <algorithm>
#include <cstdint>
#include <map>

#include "hsc/protocols/detail/settings_sections.hpp"

namespace hsc::protocols::detail {
namespace {

constexpr std::int64_t kMaxStrata = 1000;

}  // namespace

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

}  // namespace hsc::protocols::detail
