#pragma once

// Enrolment (eligibility and consent, then exactly one allocation row revealed) and withdrawal.

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hsc/base/utc_time.hpp"
#include "hsc/protocols/allocation.hpp"
#include "hsc/protocols/eligibility.hpp"
#include "hsc/protocols/protocol.hpp"

namespace hsc::protocols {

/// A bad enrolment or withdrawal request (not an ineligible candidate: that is an outcome).
class EnrolmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Withdrawal {
  base::Date date;
  std::string reason;
  bool operator==(const Withdrawal&) const = default;
};

/// An allocated participant.
struct Participant {
  std::string id;
  std::string group_id;
  std::string stratum;
  int allocation_position = 0;  ///< The revealed row's position within its stratum.
  base::Date enrolled_on;
  Consent consent;
  std::optional<Withdrawal> withdrawal;  ///< Set once withdrawn: no further sessions.
  bool operator==(const Participant&) const = default;
};

struct EnrolmentRequest {
  std::string participant_id;
  Screening screening;
  std::optional<Consent> consent;
  std::map<std::string, std::string> strata_levels;  ///< Factor id → level.
  base::Date date;
};

/// The result of an enrolment: refused (every failed criterion named, nothing revealed) or
/// allocated.
struct EnrolmentOutcome {
  std::vector<FailedCriterion> refusals;
  std::optional<Participant> participant;
  bool allocated() const { return participant.has_value(); }
};

/// Checks eligibility and consent; only if both pass reveals the next row of the participant's
/// stratum.
/// @throws EnrolmentError for an empty participant id or a table of another protocol;
///         AllocationError for bad strata levels or a stratum out of rows (nothing revealed).
EnrolmentOutcome Enrol(const Protocol& protocol, AllocationTable& table,
                       const EnrolmentRequest& request);

/// Records a withdrawal; from then on the participant has nothing due and nothing to run.
/// @throws EnrolmentError if already withdrawn or `date` is before enrolment.
void Withdraw(Participant& participant, base::Date date, std::string reason);

}  // namespace hsc::protocols
