// hsc_site_link_timing: `hsc check-timing --site` across a link on one machine (README.md,
// "Deploying at a site"). Needs root.
//
//   hsc_site_link_timing [--x X] [check-timing options ...]
//
// Makes the site tests' two hosts (tests/support/two_hosts: namespaces hsc-site-rX and
// hsc-site-sX joined by a veth pair in 10.213.X.0/30, X 99 by default, below the
// tests' leased domains, so it never meets a running test's namespaces), a site whose robot and
// station are their addresses (domain X), runs `hsc check-timing --site DIR --robot-netns
// hsc-site-rX` in the station's namespace with the options given after it (e.g. --dds-steps
// 5000 --json FILE), prints its output and exits with its exit code; the namespaces and the site
// are removed afterwards.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "hsc/app/site/site_credentials.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/two_hosts.hpp"

int main(int argc, char** argv) {
  int x = 99;
  std::vector<std::string> options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--x" && i + 1 < argc) {
      x = std::stoi(argv[++i]);
    } else {
      options.push_back(arg);
    }
  }
  if (::geteuid() != 0) {
    std::fprintf(stderr, "hsc_site_link_timing: needs root (network namespaces)\n");
    return 2;
  }
  if (x < 0 || x > 232) {
    std::fprintf(stderr, "hsc_site_link_timing: --x %d: expected 0..232 (subnet and domain)\n", x);
    return 2;
  }
  try {
    const hsc::test::TwoHosts hosts(x);
    if (!hosts.ok()) {
      std::fprintf(stderr, "hsc_site_link_timing: %s\n", hosts.error().c_str());
      return 2;
    }
    const hsc::test::TempDir dir("hsc-site-link-timing");
    const std::string site = (dir / "site").string();
    hsc::app::InitSite({.out_dir = site,
                        .site_name = "bench",
                        .robot_address = hosts.robot_address(),
                        .station_address = hosts.station_address(),
                        .domain_id = x});
    std::vector<std::string> command = {HSC_BIN, "check-timing",  "--site",
                                        site,    "--robot-netns", hosts.robot_ns()};
    command.insert(command.end(), options.begin(), options.end());
    hsc::test::ChildOptions environment;
    environment.environment = {std::string("HSC_DEVICE_BIN=") + HSC_DEVICE_BIN};
    auto hsc = hsc::test::ChildProcess::Start(hosts.OnStation(command), environment);
    auto status = hsc->WaitForExit(std::chrono::hours(1));
    if (!status) status = hsc->Stop();
    std::fputs(hsc->Output().c_str(), stdout);
    return status->exited ? status->code : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hsc_site_link_timing: %s\n", e.what());
    return 2;
  }
}
