// hsc check-timing --site: the step round trip with the site's DDS Security against a secured
// bare ping-pong and the unsecured figure of the same run, on this host and (--robot-netns, root)
// across a link between two network namespaces (label site).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "check_timing_fixture.hpp"
#include "hsc/app/cli/check_timing_measurements.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/site/site_credentials.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/two_hosts.hpp"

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

// hsc itself in the station's namespace, the robot side in the robot's, briefly: every DDS
// figure is there with finite, positive statistics (their size depends on the machine's load
// and is not asserted).
TEST(CheckTimingSite, AcrossALinkStepsAndBarePingPongsAreMeasuredUnsecuredAndSecured) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root for its network namespaces";
  const hsc::test::DomainLease lease;  // the site's domain and the link's subnet
  hsc::test::TwoHosts hosts(lease.id());
  ASSERT_TRUE(hosts.ok()) << hosts.error();
  hsc::test::TempDir dir("hsc-timing-link");
  InitSite({.out_dir = (dir / "site").string(),
            .site_name = "bench",
            .robot_address = hosts.robot_address(),
            .station_address = hosts.station_address(),
            .domain_id = lease.id()});
  const std::string json_file = (dir / "timing.json").string();
  constexpr int kSteps = 300;
  hsc::test::ChildOptions environment;
  environment.environment = {std::string("HSC_DEVICE_BIN=") + HSC_DEVICE_BIN};
  auto hsc =
      hsc::test::ChildProcess::Start(hosts.OnStation({HSC_BIN,          "check-timing",
                                                      "--site",         (dir / "site").string(),
                                                      "--robot-netns",  hosts.robot_ns(),
                                                      "--dds-steps",    std::to_string(kSteps),
                                                      "--decisions",    "50",
                                                      "--loop-seconds", "0.1",
                                                      "--frames",       "5",
                                                      "--chunks",       "1",
                                                      "--trial-closes", "1",
                                                      "--json",         json_file}),
                                     environment);
  const auto status = hsc->WaitForExit(std::chrono::seconds(180));
  ASSERT_TRUE(status.has_value()) << hsc->Output();
  // 0: every budget held, 1: one did not (this machine's load); never an error.
  ASSERT_TRUE(status->exited && (status->code == 0 || status->code == 1))
      << status->Describe() << "\n"
      << hsc->Output();

  std::ifstream in(json_file);
  const nlohmann::json all = nlohmann::json::parse(in);
  std::map<std::string, nlohmann::json> by_name;
  for (const nlohmann::json& figure : all) by_name[figure.at("name")] = figure;
  for (const char* name :
       {"dds_step_round_trip", "dds_step_round_trip_link", "dds_step_round_trip_site"}) {
    SCOPED_TRACE(name);
    ASSERT_EQ(by_name.count(name), 1u) << hsc->Output();
    const nlohmann::json& f = by_name[name];
    EXPECT_EQ(f.at("steps"), kSteps);
    EXPECT_EQ(f.at("lost"), 0);
    EXPECT_EQ(f.at("bare_lost"), 0);
    for (const char* stat : {"p50", "p99", "bare_p50", "bare_p99"}) {
      const double value = f.at(stat);
      EXPECT_TRUE(std::isfinite(value) && value > 0.0) << stat << " = " << value;
    }
    EXPECT_LE(f.at("p50").get<double>(), f.at("p99").get<double>());
    EXPECT_NE(hsc->Output().find(std::string("\n") + name + " "), std::string::npos)
        << "a row of the table: " << hsc->Output();
  }
  const nlohmann::json& link = by_name["dds_step_round_trip_link"];
  const nlohmann::json& site = by_name["dds_step_round_trip_site"];
  const std::string across = "in network namespace " + hosts.robot_ns();
  EXPECT_NE(link.at("note").get<std::string>().find(across), std::string::npos) << link;
  EXPECT_NE(site.at("note").get<std::string>().find(across), std::string::npos) << site;
  EXPECT_NE(link.at("note").get<std::string>().find("no security"), std::string::npos) << link;
  // The secured figure is set against the unsecured one over the same link, and this host's.
  EXPECT_NEAR(site.at("unsecured_p99").get<double>(), link.at("p99").get<double>(), 1e-3);
  EXPECT_NEAR(site.at("on_host_unsecured_p99").get<double>(),
              by_name["dds_step_round_trip"].at("p99").get<double>(), 1e-3);
  std::printf(
      "[latency across the link] secured step p50 %.0f p99 %.0f us, secured bare p50 %.0f p99 "
      "%.0f us; unsecured step p99 %.0f us across the link, %.0f us on one host\n",
      site.at("p50").get<double>(), site.at("p99").get<double>(), site.at("bare_p50").get<double>(),
      site.at("bare_p99").get<double>(), link.at("p99").get<double>(),
      by_name["dds_step_round_trip"].at("p99").get<double>());
}

TEST(CheckTimingSite, ARobotNamespaceWithoutASiteOrThatDoesNotExistIsRefusedByName) {
  CheckTimingOptions o;
  o.robot_netns = "hsc-no-such-namespace";
  std::ostringstream out;
  try {
    RunCheckTiming(o, out);
    ADD_FAILURE() << "no --site: refused";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("--robot-netns: needs --site DIR"), std::string::npos)
        << e.what();
  }
  o.site = "site";
  try {
    RunCheckTiming(o, out);
    ADD_FAILURE() << "no such namespace: refused";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("'hsc-no-such-namespace': no such network namespace"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hsc::app::check_timing
