#include "hsc/app/cli/check_timing_measurements.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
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

// iproute2's `ip`, for --robot-netns.
std::string IpBinary() {
  for (const char* path : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(path, X_OK) == 0) return path;
  }
  throw CommandError("--robot-netns: cannot find ip (package iproute2)");
}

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
  std::string robot_netns;               ///< the device's and the echo's (empty: this one)
};

// `binary` with `args`, in network namespace `netns` when one is named (`ip netns exec` runs
// it in place, so the pid is still the program's own).
DeviceProcess StartRobotSide(const std::string& binary, const std::vector<std::string>& args,
                             const std::string& netns) {
  if (netns.empty()) return DeviceProcess(binary, args, true);
  std::vector<std::string> wrapped = {"netns", "exec", netns, binary};
  wrapped.insert(wrapped.end(), args.begin(), args.end());
  return DeviceProcess(IpBinary(), wrapped, true);
}

Figure MeasureRoundTrips(const CheckTimingOptions& o,
                         const std::map<std::string, TimingBudget>& budgets,
                         const RoundTripSetup& setup) {
  Figure f;
  f.name = setup.name;
  f.unit = "us";
  f.budget = budgets.at(f.name);
  const DeviceProcess echo = StartRobotSide(o.echo_binary.empty() ? SelfBinary() : o.echo_binary,
                                            setup.echo_args, setup.robot_netns);
  const DeviceProcess device_process =
      StartRobotSide(o.device_binary.empty() ? FindDeviceBinary() : o.device_binary,
                     setup.device_args, setup.robot_netns);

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

// The device's lockstep command line on `domain` with `profile`, or with a site's robot folder.
std::vector<std::string> TimedDeviceArgs(int domain, const device::DdsProfile& profile,
                                         const std::string& site) {
  const device::DeviceCommandLine line{.domain = domain,
                                       .mode = "lockstep",
                                       .participant = "synthetic:skill=0.6,seed=4",
                                       .profile = profile.xml_file,
                                       .participant_profile = profile.participant_profile,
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
  plain.device_args = TimedDeviceArgs(o.domain, {o.profile, ""}, "");
  plain.echo_args = {"dds-echo", "--domain", std::to_string(plain.bare_domain), "--samples",
                     samples};
  if (!o.profile.empty()) {
    plain.echo_args.push_back("--profile");
    plain.echo_args.push_back(o.profile);
  }
  const Figure on_host = MeasureRoundTrips(o, budgets, plain);
  figures->push_back(on_host);
  if (o.site.empty()) return;

  const std::filesystem::path site_dir(o.site);
  const std::string robot = (site_dir / "robot").string();
  const std::string station_dir = (site_dir / "station").string();
  const device::SiteProfile station = device::LoadSiteProfile(station_dir);
  const std::string robot_address = device::ReadSiteHostConfig(robot).address;
  const bool across = !o.robot_netns.empty();

  // Across the link without security: the site's addresses and discovery, the plain profiles
  // in a folder of their own (removed after), in the unsecured figure's domains.
  std::optional<Figure> link;
  if (across) {
    std::error_code error;
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / ("hsc-check-timing-" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder, error);
    if (error) throw CommandError("cannot make '" + folder.string() + "': " + error.message());
    const struct RemoveAfter {
      std::filesystem::path path;
      ~RemoveAfter() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
      }
    } remove_after{folder};
    const device::DdsProfile robot_plain =
        device::WriteUnsecuredSiteProfile(robot, (folder / "robot-plain.xml").string());
    RoundTripSetup unsecured;
    unsecured.name = "dds_step_round_trip_link";
    unsecured.station =
        device::WriteUnsecuredSiteProfile(station_dir, (folder / "station-plain.xml").string());
    unsecured.device_domain = o.domain;
    unsecured.bare_domain = o.domain + 1;
    unsecured.device_args = TimedDeviceArgs(o.domain, robot_plain, "");
    unsecured.echo_args = {"dds-echo",
                           "--domain",
                           std::to_string(unsecured.bare_domain),
                           "--samples",
                           samples,
                           "--profile",
                           robot_plain.xml_file,
                           "--participant-profile",
                           robot_plain.participant_profile};
    unsecured.robot_netns = o.robot_netns;
    link = MeasureRoundTrips(o, budgets, unsecured);
    link->note += "; no security, " + station.config.address + " to " + robot_address +
                  " in network namespace " + o.robot_netns;
  }

  // The same with the site's DDS Security: the station's folder for the link and the ping, the
  // robot's for the device and the echo (its grant writes the pong), both on this host or the
  // robot's across the link.
  RoundTripSetup site;
  site.name = "dds_step_round_trip_site";
  site.station = station.profile;
  site.device_domain = station.config.domain_id;
  site.bare_domain = station.config.domain_id;  // the site's governance covers its domain only
  site.device_args = TimedDeviceArgs(0, {}, robot);
  site.echo_args = {"dds-echo", "--site", robot, "--samples", samples};
  site.robot_netns = o.robot_netns;
  Figure secured = MeasureRoundTrips(o, budgets, site);
  const auto p99 = [](const Figure& f) {
    for (const auto& [key, value] : f.stats) {
      if (key == "p99") return value;
    }
    return 0.0;
  };
  // Security's own cost: against the unsecured figure over the same path (across the link, or
  // on this host); across the link also against this host's unsecured figure.
  const Figure& unsecured = across ? *link : on_host;
  if (unsecured.measured && p99(unsecured) > 0.0) {
    secured.extra.emplace_back("unsecured_p99", p99(unsecured));
    secured.extra.emplace_back("ratio_to_unsecured", p99(secured) / p99(unsecured));
  }
  if (across && on_host.measured && p99(on_host) > 0.0) {
    secured.extra.emplace_back("on_host_unsecured_p99", p99(on_host));
  }
  secured.note += "; DDS Security of site '" + station.config.site + "', " +
                  station.config.address +
                  (across ? " to " + robot_address + " in network namespace " + o.robot_netns
                          : " on this host");
  if (link) figures->push_back(*link);
  figures->push_back(secured);
}

}  // namespace hsc::app::check_timing
