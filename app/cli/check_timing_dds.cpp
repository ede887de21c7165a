#include "hsc/app/cli/check_timing_measurements.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "hsc/app/cli/device_process.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/device/dds/latency_stats.hpp"
#include "hsc/device/dds/round_trip_timing.hpp"
#include "hsc/device/dds/site_profile.hpp"
#include "hsc/device/device_command_line.hpp"

namespace hsc::app::check_timing {
namespace {

using std::chrono::milliseconds;

std::string SelfBinary() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) throw CommandError("cannot find this program's own path (/proc/self/exe)");
  return self.string();
}

}  // namespace

namespace {

// What one measurement of steps against bare round trips runs against.
struct RoundTripSetup {
  std::string name;            ///< the figure's name
  device::DdsProfile station;  ///< the link's and the bare ping's profile
  int device_domain = 0;
  int bare_domain = 0;
  std::vector<std::string> device_args;  ///< nact3d-device's
  std::vector<std::string> echo_args;    ///< hsc dds-echo's
};

Figure MeasureRoundTrips(const CheckTimingOptions& o,
                         const std::map<std::string, TimingBudget>& budgets,
                         const RoundTripSetup& setup) {
  Figure f;
  f.name = setup.name;
  f.unit = "us";
  f.budget = budgets.at(f.name);
  const DeviceProcess echo(o.echo_binary.empty() ? SelfBinary() : o.echo_binary, setup.echo_args,
                           true);
  const DeviceProcess device_process(o.device_binary.empty() ? FindDeviceBinary() : o.device_binary,
                                     setup.device_args, true);

  device::BarePing bare(setup.station, setup.bare_domain);
  device::DdsDeviceLinkOptions link_options;
  link_options.domain_id = setup.device_domain;
  link_options.profile = setup.station;
  link_options.timing = {1.0, 1.0};
  link_options.lockstep = true;
  device::DdsDeviceLink link(link_options);
  device::DeviceControl enable;
  enable.kind = device::ControlKind::kEnable;
  if (!bare.WaitForMatch(milliseconds(20000))) {
    f.measured = false;
    f.note = "the bare echo (hsc dds-echo, pid " + std::to_string(echo.pid()) +
             ") was not discovered within 20 s";
  } else if (link.WaitForDevice(milliseconds(20000)) != device::LinkResult::kOk) {
    f.measured = false;
    f.note = "nact3d-device (pid " + std::to_string(device_process.pid()) +
             ") was not discovered within 20 s";
  } else if (link.SendControl(enable, milliseconds(5000)).result != device::LinkResult::kOk) {
    f.measured = false;
    f.note = "nact3d-device did not acknowledge the enable command within 5 s";
  } else {
    device::RoundTripTimingOptions timing;
    timing.round_trips = o.dds_steps;
    timing.block = std::min(500, std::max(1, o.dds_steps / 4));
    timing.warm_up = std::min(200, o.dds_steps);
    device::RoundTripTimingResult r = device::MeasureRoundTrips(bare, link, timing);
    const device::LatencySummary b = device::Summarize(r.bare_us);
    const device::LatencySummary s = device::Summarize(r.step_us);
    f.stats = {{"p50", s.p50_us}, {"p99", s.p99_us}, {"p999", s.p999_us}, {"max", s.max_us}};
    f.extra = {{"bare_p50", b.p50_us},
               {"bare_p99", b.p99_us},
               {"bare_max", b.max_us},
               {"ratio", b.p99_us > 0.0 ? s.p99_us / b.p99_us : 0.0}};
    f.counts = {{"steps", static_cast<std::int64_t>(s.count)},
                {"lost", static_cast<std::int64_t>(r.step_lost)},
                {"bare_lost", static_cast<std::int64_t>(r.bare_lost)}};
    f.note = std::to_string(s.count) + " lockstep steps of " +
             std::to_string(device::kTimedStepTicks) + " ticks vs " + std::to_string(b.count) +
             " bare round trips, alternating blocks, domains " +
             std::to_string(setup.device_domain) + "/" + std::to_string(setup.bare_domain);
    if (r.step_lost + r.bare_lost > 0) {
      f.measured = false;
      f.note += "; " + std::to_string(r.step_lost) + " steps and " + std::to_string(r.bare_lost) +
                " bare round trips lost";
    }
  }
  return f;
}

// The device's lockstep command line on `domain` or with a site's robot folder.
std::vector<std::string> TimedDeviceArgs(int domain, const std::string& profile,
                                         const std::string& site) {
  const device::DeviceCommandLine line{.domain = domain,
                                       .mode = "lockstep",
                                       .participant = "synthetic:skill=0.6,seed=4",
                                       .profile = profile,
                                       .site = site,
                                       .liveliness_lease_ms = 1000,
                                       .command_deadline_ms = 1000,
                                       .lockstep_wall_lease_ms = 10000};
  return device::DeviceArguments(line);
}

}  // namespace

void MeasureDdsFigure(const CheckTimingOptions& o,
                      const std::map<std::string, TimingBudget>& budgets,
                      std::vector<Figure>* figures) {
  const std::string samples = std::to_string(device::kTimedStepTicks);
  RoundTripSetup plain;
  plain.name = "dds_step_round_trip";
  plain.station =
      o.profile.empty() ? device::DefaultDdsProfile() : device::DdsProfile{o.profile, ""};
  plain.device_domain = o.domain;
  plain.bare_domain = o.domain + 1;
  plain.device_args = TimedDeviceArgs(o.domain, o.profile, "");
  plain.echo_args = {"dds-echo", "--domain", std::to_string(plain.bare_domain), "--samples",
                     samples};
  if (!o.profile.empty()) {
    plain.echo_args.push_back("--profile");
    plain.echo_args.push_back(o.profile);
  }
  figures->push_back(MeasureRoundTrips(o, budgets, plain));
  if (o.site.empty()) return;

  // The same with the site's DDS Security, both sides on this host: the station's folder for
  // the link and the ping, the robot's for the device and the echo (its grant writes the pong).
  const std::string robot = (std::filesystem::path(o.site) / "robot").string();
  const device::SiteProfile station =
      device::LoadSiteProfile((std::filesystem::path(o.site) / "station").string());
  RoundTripSetup site;
  site.name = "dds_step_round_trip_site";
  site.station = station.profile;
  site.device_domain = station.config.domain_id;
  site.bare_domain = station.config.domain_id;  // the site's governance covers its domain only
  site.device_args = TimedDeviceArgs(0, "", robot);
  site.echo_args = {"dds-echo", "--site", robot, "--samples", samples};
  Figure secured = MeasureRoundTrips(o, budgets, site);
  const Figure& unsecured = figures->front();
  const auto p99 = [](const Figure& f) {
    for (const auto& [key, value] : f.stats) {
      if (key == "p99") return value;
    }
    return 0.0;
  };
  if (unsecured.measured && p99(unsecured) > 0.0) {
    secured.extra.emplace_back("unsecured_p99", p99(unsecured));
    secured.extra.emplace_back("ratio_to_unsecured", p99(secured) / p99(unsecured));
  }
  secured.note +=
      "; DDS Security of site '" + station.config.site + "' on " + station.config.address;
  figures->push_back(secured);
}

}  // namespace hsc::app::check_timing
