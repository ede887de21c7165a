#include "hsc/app/cli/check_timing_measurements.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <system_error>

#include "hsc/app/cli/device_process.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/device/dds/latency_stats.hpp"
#include "hsc/device/dds/round_trip_timing.hpp"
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

void MeasureDdsFigure(const CheckTimingOptions& o,
                      const std::map<std::string, TimingBudget>& budgets,
                      std::vector<Figure>* figures) {
  Figure f;
  f.name = "dds_step_round_trip";
  f.unit = "us";
  f.budget = budgets.at(f.name);
  const int device_domain = o.domain;
  const int bare_domain = o.domain + 1;
  const device::DdsProfile profile =
      o.profile.empty() ? device::DefaultDdsProfile() : device::DdsProfile{o.profile, ""};

  std::vector<std::string> echo_args = {"dds-echo", "--domain", std::to_string(bare_domain),
                                        "--samples", std::to_string(device::kTimedStepTicks)};
  const device::DeviceCommandLine line{.domain = device_domain,
                                       .mode = "lockstep",
                                       .participant = "synthetic:skill=0.6,seed=4",
                                       .profile = o.profile,
                                       .liveliness_lease_ms = 1000,
                                       .command_deadline_ms = 1000,
                                       .lockstep_wall_lease_ms = 10000};
  const std::vector<std::string> device_args = device::DeviceArguments(line);
  if (!o.profile.empty()) {
    echo_args.push_back("--profile");
    echo_args.push_back(o.profile);
  }
  const DeviceProcess echo(o.echo_binary.empty() ? SelfBinary() : o.echo_binary, echo_args, true);
  const DeviceProcess device_process(o.device_binary.empty() ? FindDeviceBinary() : o.device_binary,
                                     device_args, true);

  device::BarePing bare(profile, bare_domain);
  device::DdsDeviceLinkOptions link_options;
  link_options.domain_id = device_domain;
  link_options.profile = profile;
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
             " bare round trips, alternating blocks, domains " + std::to_string(device_domain) +
             "/" + std::to_string(bare_domain);
    if (r.step_lost + r.bare_lost > 0) {
      f.measured = false;
      f.note += "; " + std::to_string(r.step_lost) + " steps and " + std::to_string(r.bare_lost) +
                " bare round trips lost";
    }
  }
  figures->push_back(f);
}

}  // namespace hsc::app::check_timing
