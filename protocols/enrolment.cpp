#include "hsc/protocols/enrolment.hpp"

#include <utility>

namespace hsc::protocols {

EnrolmentOutcome Enrol(const Protocol& protocol, AllocationTable& table,
                       const EnrolmentRequest& request) {
  if (request.participant_id.empty()) {
    throw EnrolmentError("participant id: expected a non-empty id");
  }
  if (table.protocol_id() != protocol.id) {
    throw EnrolmentError("allocation table of protocol \"" + table.protocol_id() +
                         "\": expected one of protocol \"" + protocol.id + "\"");
  }
  const std::string stratum = StratumKey(protocol, request.strata_levels);
  EnrolmentOutcome outcome;
  outcome.refusals = CheckEligibility(protocol.eligibility, request.screening);
  for (FailedCriterion& f : CheckConsent(protocol, request.consent, request.date)) {
    outcome.refusals.push_back(std::move(f));
  }
  if (!outcome.refusals.empty()) return outcome;
  const RevealedAllocation row = table.RevealNext(stratum);
  outcome.participant =
      Participant{request.participant_id, row.group_id,     row.stratum, row.position,
                  request.date,           *request.consent, std::nullopt};
  return outcome;
}

void Withdraw(Participant& participant, base::Date date, std::string reason) {
  if (participant.withdrawal) {
    throw EnrolmentError("participant " + participant.id + ": already withdrawn on " +
                         base::FormatDate(participant.withdrawal->date));
  }
  if (date < participant.enrolled_on) {
    throw EnrolmentError("participant " + participant.id + ": withdrawal date " +
                         base::FormatDate(date) + " expected on or after enrolment (" +
                         base::FormatDate(participant.enrolled_on) + ")");
  }
  participant.withdrawal = Withdrawal{date, std::move(reason)};
}

}  // namespace hsc::protocols
