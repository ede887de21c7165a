#include "hsc/tests/support/dds_domain.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <set>
#include <string>

#include "hsc/tests/support/child_process.hpp"

namespace hsc::test {
namespace {

using std::chrono::milliseconds;

int ParseDomainLine(const std::string& line) {
  return std::stoi(line.substr(line.find(' ') + 1));
}

TEST(DomainLease, IdIsInTheTestRange) {
  const DomainLease lease;
  EXPECT_GE(lease.id(), DomainLease::kFirstTestDomain);
  EXPECT_LE(lease.id(), DomainLease::kLastTestDomain);
}

TEST(DomainLease, LeasesHeldTogetherAreDistinct) {
  const DomainLease a;
  const DomainLease b;
  const DomainLease c;
  EXPECT_EQ((std::set<int>{a.id(), b.id(), c.id()}).size(), 3u);
}

TEST(DomainLease, ReleasedIdCanBeTakenAgain) {
  int first = -1;
  {
    const DomainLease lease;
    first = lease.id();
  }
  // The next lease starts its search at the same place, so it finds the id just released.
  const DomainLease again;
  EXPECT_EQ(again.id(), first);
}

TEST(DomainLease, OtherProcessesGetOtherIds) {
  const int mine = UniqueDomainId();
  auto first = ChildProcess::Start({HSC_DOMAIN_LEASE_PROBE});
  auto second = ChildProcess::Start({HSC_DOMAIN_LEASE_PROBE});
  const auto first_line = first->WaitForLine("domain ", milliseconds(10000));
  const auto second_line = second->WaitForLine("domain ", milliseconds(10000));
  ASSERT_TRUE(first_line && second_line) << first->Output() << second->Output();
  const std::set<int> ids{mine, ParseDomainLine(*first_line), ParseDomainLine(*second_line)};
  EXPECT_EQ(ids.size(), 3u);
  EXPECT_TRUE(first->Stop().Succeeded());
  EXPECT_TRUE(second->Stop().Succeeded());
}

TEST(DomainLease, IdOfADeadProcessIsFreedByTheKernel) {
  auto probe = ChildProcess::Start({HSC_DOMAIN_LEASE_PROBE});
  const auto line = probe->WaitForLine("domain ", milliseconds(10000));
  ASSERT_TRUE(line) << probe->Output();
  const int held = ParseDomainLine(*line);
  kill(probe->pid(), SIGKILL);  // no chance to clean up: only the kernel can release the lock
  ASSERT_TRUE(probe->WaitForExit(milliseconds(10000)));
  EXPECT_TRUE(DomainLease::TryTake(held).has_value())
      << "domain " << held << " stayed locked after its holder died";
}

TEST(DomainLease, HeldIdCannotBeTakenByAnotherProcess) {
  auto probe = ChildProcess::Start({HSC_DOMAIN_LEASE_PROBE});
  const auto line = probe->WaitForLine("domain ", milliseconds(10000));
  ASSERT_TRUE(line) << probe->Output();
  EXPECT_FALSE(DomainLease::TryTake(ParseDomainLine(*line)).has_value());
  EXPECT_TRUE(probe->Stop().Succeeded());
}

TEST(DomainLease, UniqueDomainIdIsStableWithinAProcess) {
  EXPECT_EQ(UniqueDomainId(), UniqueDomainId());
}

}  // namespace
}  // namespace hsc::test
