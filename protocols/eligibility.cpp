#include "hsc/protocols/eligibility.hpp"

namespace hsc::protocols {

std::vector<FailedCriterion> CheckEligibility(const EligibilityCriteria& criteria,
                                              const Screening& screening) {
  std::vector<FailedCriterion> failed;
  const std::string range =
      std::to_string(criteria.age_min_years) + "-" + std::to_string(criteria.age_max_years);
  if (!screening.age_years) {
    failed.push_back({"age", "not recorded; expected " + range + " years"});
  } else if (*screening.age_years < criteria.age_min_years ||
             *screening.age_years > criteria.age_max_years) {
    failed.push_back(
        {"age", "expected " + range + " years, got " + std::to_string(*screening.age_years)});
  }
  if (criteria.dominant_hand != HandRequirement::kAny) {
    const Hand required =
        criteria.dominant_hand == HandRequirement::kRight ? Hand::kRight : Hand::kLeft;
    if (!screening.dominant_hand) {
      failed.push_back({"dominant_hand", std::string("not recorded; expected ") +
                                             ToString(required) + "-hand dominant"});
    } else if (*screening.dominant_hand != required) {
      failed.push_back({"dominant_hand", std::string("expected ") + ToString(required) +
                                             "-hand dominant, got " +
                                             ToString(*screening.dominant_hand)});
    }
  }
  const auto exclusion = [&](bool applies, const std::optional<bool>& answer, const char* name,
                             const char* what) {
    if (!applies) return;
    if (!answer) {
      failed.push_back({name, std::string("not recorded; expected no ") + what});
    } else if (*answer) {
      failed.push_back({name, std::string("expected no ") + what + ", got one"});
    }
  };
  exclusion(criteria.exclude_upper_limb_impairment, screening.upper_limb_impairment,
            "upper_limb_impairment", "upper-limb impairment");
  exclusion(criteria.exclude_cognitive_impairment, screening.cognitive_impairment,
            "cognitive_impairment", "cognitive impairment");
  return failed;
}

std::vector<FailedCriterion> CheckConsent(const Protocol& protocol,
                                          const std::optional<Consent>& consent,
                                          base::Date enrolment_date) {
  std::vector<FailedCriterion> failed;
  if (!consent) {
    failed.push_back({"consent", "not recorded; expected consent on form " +
                                     protocol.consent_form_version + " before allocation"});
    return failed;
  }
  if (consent->form_version != protocol.consent_form_version) {
    failed.push_back({"consent", "expected form version " + protocol.consent_form_version +
                                     ", got \"" + consent->form_version + "\""});
  }
  if (!consent->date) {
    failed.push_back({"consent", "expected the date consent was given, got none"});
  } else if (*consent->date > enrolment_date) {
    failed.push_back({"consent", "expected consent on or before the enrolment date " +
                                     base::FormatDate(enrolment_date) + ", got " +
                                     base::FormatDate(*consent->date)});
  }
  return failed;
}

}  // namespace hsc::protocols
