#include "hsc/storage/records.hpp"

#include <stdexcept>

namespace hsc::storage {

const char* ToString(TrialStatus status) {
  switch (status) {
    case TrialStatus::kRunning:
      return "running";
    case TrialStatus::kComplete:
      return "complete";
    case TrialStatus::kAborted:
      return "aborted";
    case TrialStatus::kIncomplete:
      return "incomplete";
  }
  return "unknown";
}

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

TrialStatus ParseTrialStatus(const std::string& text) {
  for (TrialStatus s : {TrialStatus::kRunning, TrialStatus::kComplete, TrialStatus::kAborted,
                        TrialStatus::kIncomplete}) {
    if (text == ToString(s)) return s;
  }
  throw std::invalid_argument("trial status \"" + text +
                              "\" is unknown; expected running, complete, aborted or incomplete");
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
