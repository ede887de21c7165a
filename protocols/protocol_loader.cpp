#include "hsc/protocols/protocol_loader.hpp"

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <utility>

#include "hsc/protocols/detail/json_fields.hpp"
#include "hsc/protocols/detail/schedule_sections.hpp"
#include "hsc/protocols/detail/settings_sections.hpp"
#include "hsc/protocols/detail/strict_json.hpp"
#include "hsc/protocols/detail/study_sections.hpp"

namespace hsc::protocols {

ProtocolError::ProtocolError(std::string source, std::string pointer, std::string message)
    : std::runtime_error(source + ": " + (pointer.empty() ? std::string("(document)") : pointer) +
                         ": " + message),
      source_(std::move(source)),
      pointer_(std::move(pointer)),
      message_(std::move(message)) {}

namespace {

using namespace detail;

constexpr const char* kFormat = "hsc-protocol/1";
constexpr std::size_t kMaxFileBytes = 1 << 20;

}  // namespace

Protocol ParseProtocol(std::string_view json_text, const std::string& source,
                       ProtocolOrigin origin) {
  const Context c(source, origin == ProtocolOrigin::kStoredStudy);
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
  // An omitted settings section is an empty one: every field takes core's default. The
  // controller holds the task's model and its defaults follow the task's coupling; the metrics
  // are sampled at the controller's filter period.
  const Json absent = Json::object();
  const auto section = [&](const std::string& key) -> const Json& {
    const Json* found = o.Optional(key);
    return found != nullptr ? *found : absent;
  };
  const TaskSection task = ReadTask(c, section("task"), o.Pointer("task"));
  p.task = task.settings;
  p.controller = ReadController(c, section("controller"), o.Pointer("controller"), task.model);
  p.metrics = ReadMetrics(c, section("metrics"), o.Pointer("metrics"), p.controller.period_s);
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
