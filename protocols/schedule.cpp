#include "hsc/protocols/schedule.hpp"

#include <algorithm>
#include <map>
#include <tuple>

namespace hsc::protocols {
namespace {

std::string TrialName(const std::string& session, const std::string& set, int trial) {
  return session + "/" + set + "/trial " + std::to_string(trial);
}

std::optional<base::Date> FirstSessionDate(const ParticipantSchedule& schedule,
                                           const std::vector<TrialRecord>& done) {
  std::optional<base::Date> first;
  for (const TrialRecord& r : done) {
    if (r.session_id == schedule.sessions.front().id && (!first || r.date < *first)) first = r.date;
  }
  return first;
}

}  // namespace

ParticipantSchedule BuildSchedule(const Protocol& protocol, const std::string& group_id) {
  if (FindGroup(protocol, group_id) == nullptr) {
    throw ScheduleError("group \"" + group_id + "\": not a group of protocol " + protocol.id);
  }
  if (protocol.sessions.empty())
    throw ScheduleError("protocol " + protocol.id + ": expected sessions");
  ParticipantSchedule schedule;
  schedule.group_id = group_id;
  schedule.timing = protocol.timing;
  int session_number = 0;
  for (const SessionSpec& s : protocol.sessions) {
    ScheduledSession session{s.id,           ++session_number, s.day_offset,
                             s.earliest_day, s.latest_day,     {}};
    int set_number = 0;
    for (const SetSpec& set : s.sets) {
      session.sets.push_back(ScheduledSet{set.id, ++set_number, set.trials,
                                          AssistanceFor(protocol, group_id, s.id, set.id)});
    }
    schedule.sessions.push_back(std::move(session));
  }
  return schedule;
}

ResumeCursor NextTrial(const ParticipantSchedule& schedule, const std::vector<TrialRecord>& done,
                       bool withdrawn) {
  // Index the records by trial, checking each names a trial of the schedule.
  using Key = std::tuple<std::string, std::string, int>;
  struct Attempts {
    int last = 0;
    int complete_attempt = 0;
    std::vector<int> numbers;
  };
  std::map<Key, Attempts> attempts;
  for (const TrialRecord& r : done) {
    const auto session =
        std::find_if(schedule.sessions.begin(), schedule.sessions.end(),
                     [&](const ScheduledSession& s) { return s.id == r.session_id; });
    const ScheduledSet* set = nullptr;
    if (session != schedule.sessions.end()) {
      for (const ScheduledSet& s : session->sets) {
        if (s.id == r.set_id) set = &s;
      }
    }
    const std::string name = TrialName(r.session_id, r.set_id, r.trial);
    if (set == nullptr || r.trial < 1 || r.trial > set->trials) {
      throw ScheduleError("trial record " + name + ": not a trial of the schedule");
    }
    if (r.attempt < 1) {
      throw ScheduleError("trial record " + name + ": expected an attempt number >= 1, got " +
                          std::to_string(r.attempt));
    }
    Attempts& a = attempts[Key{r.session_id, r.set_id, r.trial}];
    if (std::find(a.numbers.begin(), a.numbers.end(), r.attempt) != a.numbers.end()) {
      throw ScheduleError("trial record " + name + ": attempt " + std::to_string(r.attempt) +
                          " recorded twice");
    }
    a.numbers.push_back(r.attempt);
    a.last = std::max(a.last, r.attempt);
    if (r.status == core::TrialStatus::kComplete) {
      if (a.complete_attempt != 0) {
        throw ScheduleError("trial record " + name + ": complete twice (attempts " +
                            std::to_string(a.complete_attempt) + " and " +
                            std::to_string(r.attempt) + ")");
      }
      a.complete_attempt = r.attempt;
    }
  }
  for (const auto& [key, a] : attempts) {
    if (a.complete_attempt != 0 && a.last > a.complete_attempt) {
      throw ScheduleError("trial record " +
                          TrialName(std::get<0>(key), std::get<1>(key), std::get<2>(key)) +
                          ": attempt " + std::to_string(a.last) + " after the complete attempt " +
                          std::to_string(a.complete_attempt));
    }
  }

  ResumeCursor cursor;
  if (withdrawn) {
    cursor.state = ResumeCursor::State::kWithdrawn;
    return cursor;
  }
  for (const ScheduledSession& session : schedule.sessions) {
    for (const ScheduledSet& set : session.sets) {
      for (int trial = 1; trial <= set.trials; ++trial) {
        const auto it = attempts.find(Key{session.id, set.id, trial});
        if (it != attempts.end() && it->second.complete_attempt != 0) continue;
        cursor.state = ResumeCursor::State::kRun;
        cursor.slot =
            TrialSlot{session.id, set.id, session.number, set.number, trial, set.assistance};
        cursor.attempt = (it == attempts.end() ? 0 : it->second.last) + 1;
        return cursor;
      }
    }
  }
  cursor.state = ResumeCursor::State::kFinished;
  return cursor;
}

ResumeCursor NextTrial(const Protocol& protocol, const Participant& participant,
                       const std::vector<TrialRecord>& done) {
  return NextTrial(BuildSchedule(protocol, participant.group_id), done,
                   participant.withdrawal.has_value());
}

std::optional<DueWindow> SessionWindow(const ParticipantSchedule& schedule, int session_number,
                                       base::Date enrolled_on,
                                       std::optional<base::Date> first_session_date) {
  if (session_number < 1 || session_number > static_cast<int>(schedule.sessions.size())) {
    throw ScheduleError("session number " + std::to_string(session_number) + ": expected 1-" +
                        std::to_string(schedule.sessions.size()));
  }
  if (session_number == 1) return DueWindow{enrolled_on, std::nullopt};
  if (!first_session_date) return std::nullopt;
  const ScheduledSession& s = schedule.sessions[static_cast<std::size_t>(session_number - 1)];
  return DueWindow{*first_session_date + std::chrono::days{s.earliest_day},
                   *first_session_date + std::chrono::days{s.latest_day}};
}

std::vector<DueSession> DueOn(const Protocol& protocol,
                              const std::vector<ParticipantProgress>& participants,
                              base::Date date) {
  std::vector<DueSession> due;
  for (const ParticipantProgress& p : participants) {
    const Participant& who = p.participant;
    if (who.withdrawal && who.withdrawal->date <= date) continue;
    const ParticipantSchedule schedule = BuildSchedule(protocol, who.group_id);
    const ResumeCursor cursor = NextTrial(schedule, p.trials, false);
    if (cursor.state != ResumeCursor::State::kRun) continue;
    const int number = cursor.slot.session_number;
    const std::optional<DueWindow> window =
        SessionWindow(schedule, number, who.enrolled_on, FirstSessionDate(schedule, p.trials));
    if (!window || date < window->earliest) continue;
    const bool started = std::any_of(p.trials.begin(), p.trials.end(), [&](const TrialRecord& r) {
      return r.session_id == cursor.slot.session_id;
    });
    due.push_back(DueSession{who.id, cursor.slot.session_id, number, *window, started,
                             window->latest.has_value() && date > *window->latest});
  }
  std::sort(due.begin(), due.end(), [](const DueSession& a, const DueSession& b) {
    return a.participant_id < b.participant_id;
  });
  return due;
}

}  // namespace hsc::protocols
