// nact3d-device: the NACT-3D robot PC's device process (ARCHITECTURE §4). The device loop behind
// DDS; a simulated arm with a participant model stands in for the hardware driver.
//
//   nact3d-device [--domain N] [--mode realtime|lockstep]
//                 [--participant person:skill=S,seed=N[,…] | synthetic:skill=S,seed=N |
//                                replay:FILE | none]
//                 [--profile FILE.xml | --site DIR] ...
//
// Prints one line per event on stdout ("ready …", "stopped …"); errors on stderr. SIGTERM
// and SIGINT stop it cleanly: the device is brought to a safe hold first.

#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include "hsc/device/dds/device_node.hpp"
#include "hsc/device/dds/site_profile.hpp"
#include "hsc/device/device_host.hpp"
#include "hsc/device/fault_text.hpp"
#include "hsc/device/real_time.hpp"

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int) {
  g_stop = true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hsc::device;
  int domain = 0;
  std::string mode = "realtime";
  std::string participant = "none";
  std::string profile;
  std::string participant_profile;
  std::string site;
  double liveliness_lease_ms = 100.0;
  double command_deadline_ms = 100.0;
  double watchdog_lease_ms = -1.0;
  double lockstep_wall_lease_ms = -1.0;
  std::uint64_t arm_seed = 1;

  CLI::App app{"nact3d-device: the NACT-3D device process (1 kHz admittance loop over DDS)"};
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--mode", mode, "clock mode: realtime (free-running 1 kHz) or lockstep")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--participant", participant,
                 "participant model at the handle: person:skill=S,seed=N[,…] | "
                 "synthetic:skill=S,seed=N | replay:FILE | none");
  app.add_option("--profile", profile,
                 "Fast DDS XML profile file (default: the shipped loopback-only profile)");
  auto* profile_option =
      app.add_option("--participant-profile", participant_profile,
                     "participant profile name in --profile (default: the file's default profile)");
  app.add_option("--site", site,
                 "the robot PC's site folder (hsc site init): DDS Security on the site network; "
                 "the domain is the site's")
      ->excludes("--profile")
      ->excludes(profile_option)
      ->excludes("--domain");
  app.add_option("--liveliness-lease-ms", liveliness_lease_ms,
                 "DDS liveliness lease of every writer; the app's link must use the same")
      ->check(CLI::Range(10.0, 60000.0));
  app.add_option("--command-deadline-ms", command_deadline_ms,
                 "FilterCommand deadline QoS; the app's link must use the same")
      ->check(CLI::Range(10.0, 60000.0));
  app.add_option("--watchdog-lease-ms", watchdog_lease_ms,
                 "watchdog: no valid command for this long while enabled -> safe hold "
                 "(default: the device configuration's, 100 ms)")
      ->check(CLI::Range(10.0, 60000.0));
  app.add_option("--lockstep-wall-lease-ms", lockstep_wall_lease_ms,
                 "lockstep: no step request for this long of wall-clock time -> safe hold "
                 "(default: the device configuration's, 2 s)")
      ->check(CLI::Range(10.0, 600000.0));
  app.add_option("--arm-seed", arm_seed, "seed of the simulated arm's sensor noise");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a bad argument exits 2 (CLI11's own codes are
    // not ours).
    return app.exit(e) == 0 ? 0 : 2;
  }

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);

  try {
    DeviceHostOptions host_options;
    host_options.config.clock_mode =
        mode == "lockstep" ? ClockMode::kLockstep : ClockMode::kRealTime;
    if (watchdog_lease_ms > 0) host_options.config.watchdog_lease_s = watchdog_lease_ms * 1e-3;
    if (lockstep_wall_lease_ms > 0) {
      host_options.config.lockstep_wall_lease_s = lockstep_wall_lease_ms * 1e-3;
    }
    host_options.participant_spec = participant;
    host_options.arm_seed = arm_seed;
    const std::uint64_t incarnation = NewIncarnationId();
    DeviceHost host(host_options, incarnation);

    DeviceNodeOptions node_options;
    if (!site.empty()) {
      const SiteProfile site_profile = LoadSiteProfile(site);
      if (site_profile.config.role != SiteRole::kRobot) {
        throw std::runtime_error("--site '" + site + "': a " + ToString(site_profile.config.role) +
                                 "'s folder; nact3d-device runs with the robot's");
      }
      domain = site_profile.config.domain_id;
      node_options.profile = site_profile.profile;
    } else if (!profile.empty()) {
      node_options.profile = {profile, participant_profile};
    }
    node_options.domain_id = domain;
    node_options.timing.liveliness_lease_s = liveliness_lease_ms * 1e-3;
    node_options.timing.filter_command_deadline_s = command_deadline_ms * 1e-3;
    // Real time: this thread serves the filter commands into the loop (DeviceNode::Run), and
    // the DDS threads made with the node's participant receive them; all run SCHED_FIFO below
    // the loop's when allowed, so a CPU-heavy program beside the device cannot starve the
    // watchdog's feed.
    std::optional<ScopedSchedFifo> real_time;
    if (mode == "realtime") real_time.emplace(kDeviceDdsPriority);
    DeviceNode node(node_options, host);

    std::printf("ready incarnation=%llu mode=%s domain=%d participant=%s%s\n",
                static_cast<unsigned long long>(incarnation), mode.c_str(), domain,
                participant.c_str(), site.empty() ? "" : " security=site");
    std::fflush(stdout);
    node.Run(g_stop);
    const DeviceStatus status = host.Status();
    const DeviceNodeCounters counters = node.counters();
    std::printf(
        "stopped mode=%d latched_faults=0x%x ticks=%llu overruns=%llu sched_fifo=%d mlockall=%d "
        "commands=%llu ignored=%llu controls=%llu command_gap_max_ms=%.1f "
        "participants_refused=%llu\n",
        static_cast<int>(status.mode), status.latched_faults,
        static_cast<unsigned long long>(status.ticks),
        static_cast<unsigned long long>(status.overruns), status.sched_fifo_granted ? 1 : 0,
        status.mlockall_granted ? 1 : 0,
        static_cast<unsigned long long>(counters.commands_received),
        static_cast<unsigned long long>(status.commands_ignored),
        static_cast<unsigned long long>(counters.controls_received), host.CommandGapMaxS() * 1e3,
        static_cast<unsigned long long>(counters.participants_refused));
    if (status.latched_faults != kFaultNone) {
      std::printf("latched: %s (%s)\n", DescribeFaults(status.latched_faults).c_str(),
                  status.fault_reason.data());
    }
    std::fflush(stdout);
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "nact3d-device: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nact3d-device: %s\n", e.what());
    return 1;
  }
}
