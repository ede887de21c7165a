#include "hsc/storage/records.hpp"

#include <stdexcept>

namespace hsc::storage {

const char* ToString(SessionStatus status) {
  switch (status) {
    case SessionStatus::kRunning:
      return "running";
    case SessionStatus::kComplete:
      return "complete";
    case SessionStatus::kAborted:
      return "aborted";
    case SessionStatus::kIncomplete:
      return "incomplete";
  }
  return "unknown";
}

SessionStatus ParseSessionStatus(const std::string& text) {
  for (SessionStatus s : {SessionStatus::kRunning, SessionStatus::kComplete,
                          SessionStatus::kAborted, SessionStatus::kIncomplete}) {
    if (text == ToString(s)) return s;
  }
  throw std::invalid_argument("session status \"" + text +
                              "\" is unknown; expected running, complete, aborted or incomplete");
}

}  // namespace hsc::storage
