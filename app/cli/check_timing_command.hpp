#pragma once

// `hsc check-timing`: the station's timing self-test. Measures every figure of ARCHITECTURE §9 that
// a station can measure on its own, prints each with its budget and pass/fail as a table,
// optionally writes them as JSON, and exits 1 when a budget fails. See app/README.md.

#include <atomic>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace hsc::app {

struct CheckTimingOptions {
  std::string json_path;             ///< --json: write the figures here too (empty: do not).
  std::vector<std::string> budgets;  ///< --budget NAME=VALUE overrides, in order.
  int decisions = 10000;             ///< Decisions per criterion, cycling the SAC states.
  double loop_seconds = 30.0;        ///< Of the device loop and of the bare loop, each.
  int dds_steps = 10000;             ///< Lockstep steps and bare round trips, each.
  int frames = 600;                  ///< Participant frames drawn.
  int chunks = 60;                   ///< One-second chunks committed.
  int trial_closes = 30;             ///< Trials closed.
  int domain = 40;                   ///< DDS domain of the device; the bare echo uses domain + 1.
  std::string profile;               ///< DDS XML profile (empty: the loopback default).
  /// A site folder (hsc site init) whose robot and station are this host: the step round trip
  /// again with DDS Security, against a secured bare ping-pong (empty: not measured).
  std::string site;
  /// With `site`: a network namespace (`ip netns exec`, root) holding the site's robot address,
  /// this process being in the station's. The secured figure's device and echo run there, and
  /// the same over the link without security (empty: both sides on this host).
  std::string robot_netns;
  std::string device_binary;  ///< nact3d-device (empty: FindDeviceBinary()).
  std::string echo_binary;    ///< The program whose `dds-echo` is the bare echo (empty:
                              ///< this executable).
  const std::atomic<bool>* interrupted = nullptr;  ///< Set by SIGINT/SIGTERM: stop early.
};

/// A figure's budget: the statistic compared and its limit (the figure passes when the
/// statistic is ≤ the limit).
struct TimingBudget {
  std::string stat;
  double limit = 0.0;
};

/// Every figure's name with its ARCHITECTURE §9 budget, in the order they are reported.
const std::vector<std::pair<std::string, TimingBudget>>& DefaultTimingBudgets();

/// Applies NAME=VALUE overrides to the default budgets. @throws CommandError naming the bad
/// item and what was expected (an unknown NAME lists the known ones; VALUE must be a finite
/// number ≥ 0).
std::map<std::string, TimingBudget> ParseTimingBudgets(const std::vector<std::string>& overrides);

/// Runs the self-test. Returns 0 when every budget holds, 1 when one fails.
/// @throws CommandError for bad options or a --json file that cannot be written.
int RunCheckTiming(const CheckTimingOptions& options, std::ostream& out);

/// `hsc dds-echo` (not listed in --help): the echo side of check-timing's bare Fast DDS
/// ping-pong, as a process of its own, until `interrupted` is set. With `site` (a host folder)
/// it uses that folder's secured profile and domain instead of `domain` and `profile`
/// (`participant_profile` in it; empty: the file's default).
int RunDdsEcho(int domain, const std::string& profile, const std::string& participant_profile,
               const std::string& site, int samples, const std::atomic<bool>* interrupted);

}  // namespace hsc::app
