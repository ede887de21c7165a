// hsc check-timing --site: the step round trip with the site's DDS Security against a secured
// bare ping-pong and the unsecured figure of the same run (label site).

#include <gtest/gtest.h>

#include "check_timing_fixture.hpp"
#include "hsc/app/cli/check_timing_measurements.hpp"
#include "hsc/app/site/site_credentials.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app::check_timing {
namespace {

TEST(CheckTimingSite, SecuredStepsAreMeasuredBesideSecuredBareRoundTripsAndTheUnsecuredOnes) {
  const DomainPair domains;
  const hsc::test::DomainLease site_domain;
  hsc::test::TempDir dir("hsc-timing-site");
  InitSite({.out_dir = (dir / "site").string(),
            .site_name = "bench",
            .robot_address = "127.0.0.1",
            .station_address = "127.0.0.1",
            .domain_id = site_domain.id()});
  CheckTimingOptions o;
  o.dds_steps = 20;
  o.domain = domains.first->id();
  o.profile = hsc::test::TestDdsProfile().xml_file;
  o.site = (dir / "site").string();
  o.device_binary = HSC_DEVICE_BIN;
  o.echo_binary = HSC_BIN;
  std::vector<Figure> figures;
  MeasureDdsFigure(o, ParseTimingBudgets({}), &figures);
  ASSERT_EQ(figures.size(), 2u);
  EXPECT_EQ(figures[0].name, "dds_step_round_trip");
  const Figure& f = figures[1];
  EXPECT_EQ(f.name, "dds_step_round_trip_site");
  ASSERT_TRUE(f.measured) << f.note;
  EXPECT_DOUBLE_EQ(*Value(f, "steps"), 20.0);
  EXPECT_DOUBLE_EQ(*Value(f, "lost"), 0.0);
  EXPECT_DOUBLE_EQ(*Value(f, "bare_lost"), 0.0);
  for (const char* key : {"p99", "bare_p99", "ratio", "unsecured_p99", "ratio_to_unsecured"}) {
    EXPECT_TRUE(Value(f, key).has_value()) << key;
  }
  EXPECT_DOUBLE_EQ(*Value(f, "unsecured_p99"), *Value(figures[0], "p99"));
  EXPECT_NE(f.note.find("domains " + std::to_string(site_domain.id())), std::string::npos)
      << f.note;
  EXPECT_NE(f.note.find("DDS Security of site 'bench'"), std::string::npos) << f.note;
  std::printf(
      "[latency] secured step p99 %.0f us, secured bare p99 %.0f us, unsecured step p99 "
      "%.0f us\n",
      *Value(f, "p99"), *Value(f, "bare_p99"), *Value(f, "unsecured_p99"));
}

}  // namespace
}  // namespace hsc::app::check_timing
