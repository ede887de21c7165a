// hsc_dds_pingpong: the bare Fast DDS round trip that the lockstep step is measured against.
//
//   hsc_dds_pingpong --domain N [--profile FILE.xml] [--round-trips 10000] [--samples 17]
//
// The ping side starts its echo side as a child process (this program with --role echo),
// then sends a FilterCommand and waits for a DeviceSamples batch of --samples samples with the
// same sequence number, --round-trips times (after a short warm-up), with device/dds's
// BarePing and BareEcho (which `hsc check-timing` also uses). Prints
//   bare_pingpong round_trips=… lost=… p50_us=… p99_us=… max_us=…
// A reply missing for a second counts as lost (the measurement never hangs).

#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "hsc/device/dds/latency_stats.hpp"
#include "hsc/device/dds/round_trip_timing.hpp"
#include "hsc/device/messages.hpp"

extern char** environ;

namespace hsc::device {
namespace {

using WallClock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void OnSignal(int) {
  g_stop = true;
}

struct Options {
  std::string role = "ping";
  int domain = -1;
  std::string profile;
  int round_trips = 10000;
  int samples = 17;
};

DdsProfile ProfileOf(const Options& options) {
  return options.profile.empty() ? DefaultDdsProfile() : DdsProfile{options.profile, ""};
}

int RunEcho(const Options& options) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  const BareEcho echo(ProfileOf(options), options.domain, options.samples);
  std::printf("echo ready\n");
  std::fflush(stdout);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return 0;
}

int RunPing(const Options& options, const char* self) {
  BarePing ping(ProfileOf(options), options.domain);

  const std::string domain = std::to_string(options.domain);
  const std::string samples = std::to_string(options.samples);
  std::vector<std::string> args = {self,   "--role",    "echo", "--domain",
                                   domain, "--samples", samples};
  if (!options.profile.empty()) {
    args.push_back("--profile");
    args.push_back(options.profile);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t child = -1;
  if (posix_spawn(&child, self, nullptr, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "hsc_dds_pingpong: could not start the echo process %s\n", self);
    return 1;
  }
  int code = 0;
  if (!ping.WaitForMatch(std::chrono::seconds(20))) {
    std::fprintf(stderr, "hsc_dds_pingpong: the echo process was not discovered in 20 s\n");
    code = 1;
  } else {
    std::vector<double> round_trips_us;
    round_trips_us.reserve(static_cast<std::size_t>(options.round_trips));
    std::size_t lost = 0;
    constexpr int kWarmUp = 200;
    for (int i = 0; i < kWarmUp + options.round_trips && !g_stop; ++i) {
      const auto start = WallClock::now();
      const bool got = ping.RoundTrip(std::chrono::milliseconds(1000));
      const auto end = WallClock::now();
      if (i < kWarmUp) continue;
      if (!got) {
        ++lost;
        continue;
      }
      round_trips_us.push_back(std::chrono::duration<double, std::micro>(end - start).count());
    }
    LatencySummary summary = Summarize(round_trips_us);
    PrintSummary("bare_pingpong", summary, lost);
  }
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  return code;
}

}  // namespace
}  // namespace hsc::device

int main(int argc, char** argv) {
  hsc::device::Options options;
  CLI::App app{"Bare Fast DDS ping-pong of the lockstep step's message sizes"};
  app.add_option("--role", options.role, "ping (measures; starts the echo) or echo")
      ->check(CLI::IsMember({"ping", "echo"}));
  app.add_option("--domain", options.domain, "DDS domain id")
      ->required()
      ->check(CLI::Range(0, 232));
  app.add_option("--profile", options.profile, "Fast DDS XML profile (default: loopback only)");
  app.add_option("--round-trips", options.round_trips, "measured round trips")
      ->check(CLI::PositiveNumber);
  app.add_option("--samples", options.samples, "samples per reply batch")
      ->check(CLI::Range(1, hsc::device::kMaxSamplesPerBatch));
  CLI11_PARSE(app, argc, argv);

  struct sigaction action {};
  action.sa_handler = hsc::device::OnSignal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  try {
    if (options.role == "echo") return hsc::device::RunEcho(options);
    return hsc::device::RunPing(options, "/proc/self/exe");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hsc_dds_pingpong: %s\n", e.what());
    return 1;
  }
}
