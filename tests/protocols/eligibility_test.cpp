#include "hsc/protocols/eligibility.hpp"

#include <gtest/gtest.h>

#include "protocols_test_util.hpp"

namespace hsc::protocols {
namespace {

Screening Eligible() {
  return Screening{30, Hand::kRight, false, false};
}

std::vector<std::string> Names(const std::vector<FailedCriterion>& failed) {
  std::vector<std::string> names;
  for (const FailedCriterion& f : failed) names.push_back(f.criterion);
  return names;
}

TEST(Eligibility, ThePapersCriteriaAcceptAHealthyRightHandedAdult) {
  EXPECT_TRUE(CheckEligibility(EligibilityCriteria{}, Eligible()).empty());
}

TEST(Eligibility, AgeLimitsAreInclusive) {
  const EligibilityCriteria criteria;
  for (int age : {18, 50}) {
    Screening s = Eligible();
    s.age_years = age;
    EXPECT_TRUE(CheckEligibility(criteria, s).empty()) << age;
  }
}

TEST(Eligibility, EachCriterionIsRefusedOnItsOwn) {
  const EligibilityCriteria criteria;
  struct Case {
    Screening screening;
    FailedCriterion expected;
  };
  std::vector<Case> cases;
  Screening s = Eligible();
  s.age_years = 17;
  cases.push_back({s, {"age", "expected 18-50 years, got 17"}});
  s = Eligible();
  s.age_years = 51;
  cases.push_back({s, {"age", "expected 18-50 years, got 51"}});
  s = Eligible();
  s.dominant_hand = Hand::kLeft;
  cases.push_back({s, {"dominant_hand", "expected right-hand dominant, got left"}});
  s = Eligible();
  s.upper_limb_impairment = true;
  cases.push_back({s, {"upper_limb_impairment", "expected no upper-limb impairment, got one"}});
  s = Eligible();
  s.cognitive_impairment = true;
  cases.push_back({s, {"cognitive_impairment", "expected no cognitive impairment, got one"}});
  for (const Case& c : cases) {
    EXPECT_EQ(CheckEligibility(criteria, c.screening), std::vector<FailedCriterion>{c.expected})
        << c.expected.criterion;
  }
}

TEST(Eligibility, EveryFailedCriterionIsNamed) {
  const Screening s{60, Hand::kLeft, true, true};
  EXPECT_EQ(Names(CheckEligibility(EligibilityCriteria{}, s)),
            (std::vector<std::string>{"age", "dominant_hand", "upper_limb_impairment",
                                      "cognitive_impairment"}));
}

TEST(Eligibility, AnAnswerNotRecordedFailsItsCriterion) {
  const std::vector<FailedCriterion> failed = CheckEligibility(EligibilityCriteria{}, Screening{});
  EXPECT_EQ(Names(failed),
            (std::vector<std::string>{"age", "dominant_hand", "upper_limb_impairment",
                                      "cognitive_impairment"}));
  EXPECT_EQ(failed[0].reason, "not recorded; expected 18-50 years");
}

TEST(Eligibility, CriteriaAreConfigurable) {
  const EligibilityCriteria any{40, 80, HandRequirement::kAny, false, false};
  EXPECT_TRUE(CheckEligibility(any, Screening{70, Hand::kLeft, true, true}).empty());
  EXPECT_TRUE(
      CheckEligibility(any, Screening{70, std::nullopt, std::nullopt, std::nullopt}).empty());
  EXPECT_EQ(Names(CheckEligibility(any, Eligible())), std::vector<std::string>{"age"});
  const EligibilityCriteria left{18, 50, HandRequirement::kLeft, true, true};
  EXPECT_EQ(Names(CheckEligibility(left, Eligible())), std::vector<std::string>{"dominant_hand"});
}

TEST(Consent, OnTheProtocolsFormAndDatedAllowsAllocation) {
  const Protocol p = test::MakeProtocol({1, 1});
  const base::Date today = base::ParseDate("2026-03-10");
  EXPECT_TRUE(CheckConsent(p, Consent{"form-1", base::ParseDate("2026-03-10")}, today).empty());
  EXPECT_TRUE(CheckConsent(p, Consent{"form-1", base::ParseDate("2026-03-01")}, today).empty());
}

TEST(Consent, MissingWrongFormUndatedOrFutureIsRefused) {
  const Protocol p = test::MakeProtocol({1, 1});
  const base::Date today = base::ParseDate("2026-03-10");
  EXPECT_EQ(CheckConsent(p, std::nullopt, today),
            (std::vector<FailedCriterion>{
                {"consent", "not recorded; expected consent on form form-1 before allocation"}}));
  EXPECT_EQ(
      CheckConsent(p, Consent{"form-0", today}, today),
      (std::vector<FailedCriterion>{{"consent", "expected form version form-1, got \"form-0\""}}));
  EXPECT_EQ(
      CheckConsent(p, Consent{"form-1", std::nullopt}, today),
      (std::vector<FailedCriterion>{{"consent", "expected the date consent was given, got none"}}));
  EXPECT_EQ(CheckConsent(p, Consent{"form-1", base::ParseDate("2026-03-11")}, today),
            (std::vector<FailedCriterion>{
                {"consent",
                 "expected consent on or before the enrolment date 2026-03-10, got 2026-03-11"}}));
}

}  // namespace
}  // namespace hsc::protocols
