#include "hsc/protocols/protocol.hpp"

namespace hsc::protocols {

const Group* FindGroup(const Protocol& protocol, const std::string& group_id) {
  for (const Group& g : protocol.groups) {
    if (g.id == group_id) return &g;
  }
  return nullptr;
}

int RatioSum(const Protocol& protocol) {
  int sum = 0;
  for (const Group& g : protocol.groups) sum += g.ratio;
  return sum;
}

AssistanceSettings AssistanceFor(const Protocol& protocol, const std::string& group_id,
                                 const std::string& session_id, const std::string& set_id) {
  for (const AssistanceEntry& e : protocol.assistance) {
    if (e.group_id == group_id && e.session_id == session_id && e.set_id == set_id) {
      return e.assistance;
    }
  }
  return AssistanceSettings{};
}

const char* ToString(Hand hand) {
  return hand == Hand::kLeft ? "left" : "right";
}

const char* ToString(HandRequirement requirement) {
  switch (requirement) {
    case HandRequirement::kAny:
      return "any";
    case HandRequirement::kLeft:
      return "left";
    case HandRequirement::kRight:
      return "right";
  }
  return "?";
}

}  // namespace hsc::protocols
