#include "hsc/app/cli/check_timing_measurements.hpp"

#include <gtest/gtest.h>

#include "check_timing_fixture.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"

namespace hsc::app::check_timing {
namespace {

TEST(CheckTimingDds, StepsToARealDeviceAndBareRoundTripsAreAllMeasured) {
  const DomainPair domains;
  CheckTimingOptions o;
  o.dds_steps = 20;
  o.domain = domains.first->id();
  o.profile = hsc::test::TestDdsProfile().xml_file;
  o.device_binary = HSC_DEVICE_BIN;
  o.echo_binary = HSC_BIN;
  const Figure f = OnlyFigure(MeasureDdsFigure, o);
  EXPECT_EQ(f.name, "dds_step_round_trip");
  ASSERT_TRUE(f.measured) << f.note;
  EXPECT_DOUBLE_EQ(*Value(f, "steps"), 20.0);
  EXPECT_DOUBLE_EQ(*Value(f, "lost"), 0.0);
  EXPECT_DOUBLE_EQ(*Value(f, "bare_lost"), 0.0);
  for (const char* key : {"p50", "p99", "p999", "max", "bare_p50", "bare_p99", "ratio"}) {
    EXPECT_TRUE(Value(f, key).has_value()) << key;
  }
  EXPECT_NE(f.note.find("domains " + std::to_string(o.domain) + "/" + std::to_string(o.domain + 1)),
            std::string::npos)
      << f.note;
}

}  // namespace
}  // namespace hsc::app::check_timing
