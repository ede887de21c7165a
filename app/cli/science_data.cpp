#include "hsc/app/cli/science_data.hpp"

#include <algorithm>
#include <map>
#include <tuple>
#include <utility>

#include "hsc/app/cli/science_statistics.hpp"
#include "hsc/app/cli/station.hpp"

namespace hsc::app::science {

StudyData LoadStudyData(storage::Database& db, const std::string& study_code) {
  const StudyContext context = LoadStudy(db, study_code);
  StudyData data;
  data.study_code = context.study.code;
  for (const storage::ParticipantRecord& record : db.ListParticipants(context.study.id)) {
    Participant p;
    p.code = record.code;
    p.group = record.group_code;
    p.synthetic_skill = record.synthetic_skill;
    for (const storage::SessionRecord& s : db.ListSessions(record.id)) {
      // The last complete attempt of each set and trial number.
      std::map<std::pair<int, int>, storage::TrialRecord> latest;
      for (const storage::TrialRecord& t : db.ListTrialsOfSession(s.id)) {
        if (t.status != core::TrialStatus::kComplete) continue;
        auto [it, inserted] = latest.try_emplace({t.set_number, t.trial_number}, t);
        if (!inserted && t.attempt > it->second.attempt) it->second = t;
      }
      for (const auto& [key, t] : latest) {
        Trial trial;
        trial.trial_id = t.id;
        trial.session_number = s.session_number;
        trial.set_number = t.set_number;
        trial.trial_number = t.trial_number;
        trial.assistance = t.assistance.empty() ? "none" : t.assistance;
        trial.shadow_criterion = t.shadow_criterion;
        trial.metrics = t.metrics;
        p.trials.push_back(std::move(trial));
      }
    }
    std::stable_sort(p.trials.begin(), p.trials.end(), [](const Trial& a, const Trial& b) {
      return std::tie(a.session_number, a.set_number, a.trial_number) <
             std::tie(b.session_number, b.set_number, b.trial_number);
    });
    data.participants.push_back(std::move(p));
  }
  return data;
}

std::vector<const Trial*> FirstSet(const Participant& p) {
  std::vector<const Trial*> first;
  if (p.trials.empty()) return first;
  const int session = p.trials.front().session_number;
  const int set = p.trials.front().set_number;
  for (const Trial& t : p.trials) {
    if (t.session_number == session && t.set_number == set) first.push_back(&t);
  }
  return first;
}

double MeanOf(const std::vector<const Trial*>& trials, const Measure& measure) {
  std::vector<double> v;
  for (const Trial* t : trials) {
    if (const std::optional<double> value = measure.Of(*t)) v.push_back(*value);
  }
  return Mean(v);
}

}  // namespace hsc::app::science
