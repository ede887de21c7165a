#include "hsc/protocols/enrolment.hpp"

#include <gtest/gtest.h>

#include "hsc/protocols/schedule.hpp"
#include "protocols_test_util.hpp"

namespace hsc::protocols {
namespace {

struct Study {
  Protocol protocol = test::MakeProtocol({1, 1}, {{"sex", {"female", "male"}}});
  AllocationTableData data = GenerateAllocationTable(protocol, 42, 4, {2});
  AllocationTable table = AllocationTable::Import(protocol, WriteAllocationCsv(data), "t.csv");

  std::string GroupAt(const std::string& stratum, int position) const {
    for (const AllocationRow& r : data.rows) {
      if (r.stratum == stratum && r.position == position) return r.group_id;
    }
    return "";
  }
};

EnrolmentRequest Request(const std::string& id) {
  EnrolmentRequest r;
  r.participant_id = id;
  r.screening = Screening{25, Hand::kRight, false, false};
  r.consent = Consent{"form-1", base::ParseDate("2026-05-01")};
  r.strata_levels = {{"sex", "female"}};
  r.date = base::ParseDate("2026-05-02");
  return r;
}

TEST(Enrolment, AnEligibleConsentedParticipantGetsTheNextRowOfTheirStratum) {
  Study s;
  const EnrolmentOutcome a = Enrol(s.protocol, s.table, Request("P01"));
  ASSERT_TRUE(a.allocated());
  EXPECT_TRUE(a.refusals.empty());
  EXPECT_EQ(a.participant->id, "P01");
  EXPECT_EQ(a.participant->stratum, "sex=female");
  EXPECT_EQ(a.participant->allocation_position, 1);
  EXPECT_EQ(a.participant->group_id, s.GroupAt("sex=female", 1));
  EXPECT_EQ(a.participant->enrolled_on, base::ParseDate("2026-05-02"));
  EXPECT_FALSE(a.participant->withdrawal.has_value());
  const EnrolmentOutcome b = Enrol(s.protocol, s.table, Request("P02"));
  ASSERT_TRUE(b.allocated());
  EXPECT_EQ(b.participant->group_id, s.GroupAt("sex=female", 2));
  // Blocks of two: the second participant of the stratum lands in the other group.
  EXPECT_NE(a.participant->group_id, b.participant->group_id);
}

TEST(Enrolment, AnIneligibleParticipantIsRefusedWithEveryReasonAndRevealsNothing) {
  Study s;
  EnrolmentRequest r = Request("P01");
  r.screening.age_years = 70;
  r.screening.cognitive_impairment = true;
  r.consent.reset();
  const EnrolmentOutcome o = Enrol(s.protocol, s.table, r);
  EXPECT_FALSE(o.allocated());
  ASSERT_EQ(o.refusals.size(), 3u);
  EXPECT_EQ(o.refusals[0].criterion, "age");
  EXPECT_EQ(o.refusals[1].criterion, "cognitive_impairment");
  EXPECT_EQ(o.refusals[2].criterion, "consent");
  EXPECT_EQ(s.table.RevealedCount("sex=female"), 0);
}

TEST(Enrolment, MissingConsentMeansNoAllocation) {
  Study s;
  EnrolmentRequest r = Request("P01");
  r.consent.reset();
  const EnrolmentOutcome o = Enrol(s.protocol, s.table, r);
  EXPECT_FALSE(o.allocated());
  ASSERT_EQ(o.refusals.size(), 1u);
  EXPECT_EQ(o.refusals[0].criterion, "consent");
  EXPECT_EQ(s.table.RevealedCount("sex=female"), 0);
  // The next consented participant still gets the first row.
  const EnrolmentOutcome next = Enrol(s.protocol, s.table, Request("P02"));
  ASSERT_TRUE(next.allocated());
  EXPECT_EQ(next.participant->allocation_position, 1);
}

TEST(Enrolment, ConsentOnAnotherFormVersionMeansNoAllocation) {
  Study s;
  EnrolmentRequest r = Request("P01");
  r.consent->form_version = "form-0";
  EXPECT_FALSE(Enrol(s.protocol, s.table, r).allocated());
  EXPECT_EQ(s.table.RevealedCount("sex=female"), 0);
}

TEST(Enrolment, BadStrataOrAForeignTableThrowWithoutRevealing) {
  Study s;
  EnrolmentRequest r = Request("P01");
  r.strata_levels = {{"sex", "unknown"}};
  EXPECT_THROW(Enrol(s.protocol, s.table, r), AllocationError);
  Protocol other = s.protocol;
  other.id = "other-study";
  EXPECT_THROW(Enrol(other, s.table, Request("P01")), EnrolmentError);
  EXPECT_THROW(Enrol(s.protocol, s.table, Request("")), EnrolmentError);
  EXPECT_EQ(s.table.RevealedCount("sex=female"), 0);
}

TEST(Enrolment, AnExhaustedStratumIsAnErrorOtherStrataGoOn) {
  Study s;
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(Enrol(s.protocol, s.table, Request("F" + std::to_string(i))).allocated());
  EXPECT_THROW(Enrol(s.protocol, s.table, Request("F9")), AllocationError);
  EnrolmentRequest male = Request("M1");
  male.strata_levels = {{"sex", "male"}};
  EXPECT_TRUE(Enrol(s.protocol, s.table, male).allocated());
}

TEST(Withdrawal, IsRecordedOnceAndNotBeforeEnrolment) {
  Study s;
  Participant p = *Enrol(s.protocol, s.table, Request("P01")).participant;
  EXPECT_THROW(Withdraw(p, base::ParseDate("2026-05-01"), "too early"), EnrolmentError);
  Withdraw(p, base::ParseDate("2026-05-20"), "moved away");
  ASSERT_TRUE(p.withdrawal.has_value());
  EXPECT_EQ(p.withdrawal->date, base::ParseDate("2026-05-20"));
  EXPECT_EQ(p.withdrawal->reason, "moved away");
  EXPECT_THROW(Withdraw(p, base::ParseDate("2026-05-21"), "again"), EnrolmentError);
}

TEST(Withdrawal, StopsEveryFurtherTrial) {
  Study s;
  Participant p = *Enrol(s.protocol, s.table, Request("P01")).participant;
  EXPECT_EQ(NextTrial(s.protocol, p, {}).state, ResumeCursor::State::kRun);
  Withdraw(p, base::ParseDate("2026-05-03"), "");
  EXPECT_EQ(NextTrial(s.protocol, p, {}).state, ResumeCursor::State::kWithdrawn);
}

}  // namespace
}  // namespace hsc::protocols
