#pragma once

// Eligibility (the protocol's inclusion criteria; the paper's by default: 18–50 years,
// right-hand dominant, no upper-limb or cognitive impairment) and informed consent.

#include <optional>
#include <string>
#include <vector>

#include "hsc/base/utc_time.hpp"
#include "hsc/protocols/protocol.hpp"

namespace hsc::protocols {

/// What screening recorded about a candidate. An answer not recorded fails its criterion.
struct Screening {
  std::optional<int> age_years;
  std::optional<Hand> dominant_hand;
  std::optional<bool> upper_limb_impairment;
  std::optional<bool> cognitive_impairment;
};

/// One criterion a candidate does not meet: `criterion` is "age", "dominant_hand",
/// "upper_limb_impairment", "cognitive_impairment" or "consent"; `reason` says why.
struct FailedCriterion {
  std::string criterion;
  std::string reason;
  bool operator==(const FailedCriterion&) const = default;
};

/// Every criterion the candidate fails, in the order above; empty when eligible.
std::vector<FailedCriterion> CheckEligibility(const EligibilityCriteria& criteria,
                                              const Screening& screening);

/// Informed consent as recorded.
struct Consent {
  std::string form_version;        ///< Must equal Protocol::consent_form_version.
  std::optional<base::Date> date;  ///< Must be recorded, and not after the enrolment date.
  bool operator==(const Consent&) const = default;
};

/// The consent problems (criterion "consent"), empty when consent allows allocation on
/// `enrolment_date`.
std::vector<FailedCriterion> CheckConsent(const Protocol& protocol,
                                          const std::optional<Consent>& consent,
                                          base::Date enrolment_date);

}  // namespace hsc::protocols
