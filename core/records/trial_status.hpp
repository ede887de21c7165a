#pragma once

// Where a trial stands (ARCHITECTURE §5): the one status that the session runner reports, the
// schedule reads and the database stores. Header-only, so that the records of core/records/
// need no line of core's build of their own.

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hsc::core {

/// A trial's status. Each user sees a subset: the session runner ends a trial complete or
/// aborted; the database writes it running at its start and finds it incomplete after a station
/// stopped during it; the schedule asks only whether an attempt is complete.
enum class TrialStatus {
  kRunning,     ///< Started, not ended (yet).
  kComplete,    ///< Ran to its end.
  kAborted,     ///< Ended early by the operator or a fault; repeated as a new attempt.
  kIncomplete,  ///< Found running when the station's database was opened again.
};

/// Every TrialStatus, in the order of its text below (the database's check lists them so).
inline constexpr std::array<TrialStatus, 4> kTrialStatuses = {
    TrialStatus::kRunning, TrialStatus::kComplete, TrialStatus::kAborted, TrialStatus::kIncomplete};

/// "running", "complete", "aborted" or "incomplete".
constexpr std::string_view ToString(TrialStatus status) {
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

/// The status `text` names (ToString's text, exactly).
/// @throws std::invalid_argument naming the text and the accepted values.
inline TrialStatus ParseTrialStatus(std::string_view text) {
  for (TrialStatus status : kTrialStatuses) {
    if (text == ToString(status)) return status;
  }
  std::string accepted;
  for (std::size_t i = 0; i < kTrialStatuses.size(); ++i) {
    if (i > 0) accepted += i + 1 == kTrialStatuses.size() ? " or " : ", ";
    accepted += ToString(kTrialStatuses[i]);
  }
  throw std::invalid_argument("trial status \"" + std::string(text) + "\" is unknown; expected " +
                              accepted);
}

}  // namespace hsc::core
