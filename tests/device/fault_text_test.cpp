#include "hsc/device/fault_text.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "hsc/device/messages.hpp"

namespace hsc::device {
namespace {

constexpr std::uint32_t kEveryNamedBit[] = {
    kFaultWatchdog, kFaultEStop,   kFaultWorkspace,        kFaultVelocity, kFaultForceClamp,
    kFaultSensor,   kFaultOverrun, kFaultLockstepDeadline, kFaultShutdown};

TEST(FaultText, EveryFaultBitHasItsOwnWords) {
  std::set<std::string> seen;
  for (const std::uint32_t bit : kEveryNamedBit) {
    const std::string name = FaultName(bit);
    EXPECT_NE(name, FaultName(1u << 31)) << "bit 0x" << std::hex << bit << " has no text";
    EXPECT_TRUE(seen.insert(name).second) << "two bits share the text '" << name << "'";
  }
}

TEST(FaultText, MomentaryAndLatchedFaultsSayWhichTheyAre) {
  for (const std::uint32_t bit :
       {kFaultWorkspace, kFaultVelocity, kFaultForceClamp, kFaultSensor, kFaultOverrun}) {
    EXPECT_NE(std::string(FaultName(bit)).find("(momentary)"), std::string::npos) << FaultName(bit);
  }
  for (const std::uint32_t bit :
       {kFaultWatchdog, kFaultEStop, kFaultLockstepDeadline, kFaultShutdown}) {
    EXPECT_NE(std::string(FaultName(bit)).find("(latched)"), std::string::npos) << FaultName(bit);
  }
}

TEST(FaultText, DescribesEverySetBitLowestFirstAndNothingForNone) {
  EXPECT_EQ(DescribeFaults(kFaultNone), "");
  EXPECT_EQ(DescribeFaults(kFaultForceClamp | kFaultWatchdog),
            std::string(FaultName(kFaultWatchdog)) + "; " + FaultName(kFaultForceClamp));
  EXPECT_EQ(DescribeFaults(1u << 20), "unknown fault bit 0x100000");
}

}  // namespace
}  // namespace hsc::device
