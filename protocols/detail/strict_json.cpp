#include "hsc/protocols/detail/strict_json.hpp"

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "hsc/protocols/text_file.hpp"

namespace hsc::protocols::detail {
namespace {

constexpr int kMaxDepth = 32;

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

}  // namespace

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

}  // namespace hsc::protocols::detail
