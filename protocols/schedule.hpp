#pragma once

// The schedule engine: a participant's ordered sessions → sets → trials with the assistance of
// each, the window in which each session is due, what is due on a date across participants,
// and the resume cursor (the next trial to run given the trials done).

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hsc/base/utc_time.hpp"
#include "hsc/core/records/trial_status.hpp"
#include "hsc/protocols/enrolment.hpp"
#include "hsc/protocols/protocol.hpp"

namespace hsc::protocols {

/// Trial records or a group that do not fit the protocol.
class ScheduleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScheduledSet {
  std::string id;
  int number = 0;  ///< 1-based within the session.
  int trials = 0;
  AssistanceSettings assistance;
};

struct ScheduledSession {
  std::string id;
  int number = 0;  ///< 1-based.
  int day_offset = 0;
  int earliest_day = 0;
  int latest_day = 0;
  std::vector<ScheduledSet> sets;
};

/// What one group's participant does, in order.
struct ParticipantSchedule {
  std::string group_id;
  Timing timing;
  std::vector<ScheduledSession> sessions;
};

/// @throws ScheduleError if the group is not in the protocol.
ParticipantSchedule BuildSchedule(const Protocol& protocol, const std::string& group_id);

/// One attempt at a trial, as stored.
struct TrialRecord {
  std::string session_id;
  std::string set_id;
  int trial = 0;    ///< 1-based within the set.
  int attempt = 0;  ///< 1-based; a re-run is a new attempt, never an overwrite.
  /// The schedule asks only whether the attempt is complete: running, aborted and incomplete
  /// alike leave the trial to run again.
  core::TrialStatus status = core::TrialStatus::kIncomplete;
  base::Date date;
};

/// A trial of the schedule.
struct TrialSlot {
  std::string session_id;
  std::string set_id;
  int session_number = 0;
  int set_number = 0;
  int trial = 0;  ///< 1-based within the set.
  AssistanceSettings assistance;
};

struct ResumeCursor {
  enum class State {
    kRun,        ///< Run `slot` as attempt `attempt`.
    kFinished,   ///< Every trial is complete.
    kWithdrawn,  ///< The participant withdrew: nothing more runs.
  };
  State state = State::kFinished;
  TrialSlot slot;   ///< Meaningful for kRun.
  int attempt = 0;  ///< Meaningful for kRun: one more than the slot's last attempt.
};

/// The first trial in schedule order without a complete attempt, and its next attempt number.
/// @throws ScheduleError for records naming no trial of the schedule, a repeated attempt
///         number, or an attempt after a complete one.
ResumeCursor NextTrial(const ParticipantSchedule& schedule, const std::vector<TrialRecord>& done,
                       bool withdrawn);

/// NextTrial for a participant (withdrawn participants get kWithdrawn).
ResumeCursor NextTrial(const Protocol& protocol, const Participant& participant,
                       const std::vector<TrialRecord>& done);

/// A session's due window: the first session is due from enrolment on (no end); a later one
/// from first-session date + earliest_day to first-session date + latest_day.
struct DueWindow {
  base::Date earliest;
  std::optional<base::Date> latest;  ///< Empty: open-ended.
};

/// The window of `session_number` (1-based) for a participant, or nothing when it cannot be
/// known yet (a later session before the first session took place).
std::optional<DueWindow> SessionWindow(const ParticipantSchedule& schedule, int session_number,
                                       base::Date enrolled_on,
                                       std::optional<base::Date> first_session_date);

struct ParticipantProgress {
  Participant participant;
  std::vector<TrialRecord> trials;
};

/// A session due for a participant. The group is deliberately not part of it.
struct DueSession {
  std::string participant_id;
  std::string session_id;
  int session_number = 0;
  DueWindow window;
  bool started = false;  ///< Some trial of the session has a record.
  bool overdue = false;  ///< `date` is past the window's end.
};

/// For each participant not withdrawn by `date` and not finished: their next session, if its
/// window has opened by `date` (overdue ones included and flagged). Ordered by participant id.
/// @throws ScheduleError as NextTrial does.
std::vector<DueSession> DueOn(const Protocol& protocol,
                              const std::vector<ParticipantProgress>& participants,
                              base::Date date);

}  // namespace hsc::protocols
