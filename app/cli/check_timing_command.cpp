#include "hsc/app/cli/check_timing_command.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "hsc/app/cli/check_timing_figure.hpp"
#include "hsc/app/cli/check_timing_measurements.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/device/dds/round_trip_timing.hpp"
#include "hsc/device/dds/site_profile.hpp"

namespace hsc::app {
namespace {

using check_timing::Clock;
using check_timing::Figure;
using check_timing::Judge;
using check_timing::Value;
using std::chrono::milliseconds;

bool Interrupted(const CheckTimingOptions& o) {
  return o.interrupted != nullptr && o.interrupted->load();
}

// --- output -------------------------------------------------------------------------------

std::string Number(double v) {
  char buffer[32];
  if (std::fabs(v) >= 100.0 || v == std::floor(v)) {
    std::snprintf(buffer, sizeof buffer, "%.0f", v);
  } else if (std::fabs(v) >= 1.0) {
    std::snprintf(buffer, sizeof buffer, "%.2f", v);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.3g", v);
  }
  return buffer;
}

std::string Cell(const Figure& f, const char* key) {
  const std::optional<double> v = Value(f, key);
  return v ? Number(*v) : "-";
}

void PrintTable(const std::vector<Figure>& figures, std::ostream& out) {
  char line[256];
  std::snprintf(line, sizeof line, "%-26s %-11s %9s %9s %9s %9s %9s  %-18s %s\n", "figure", "unit",
                "p50", "p99", "p99.9", "max", "bare p99", "budget", "result");
  out << line;
  for (const Figure& f : figures) {
    const std::string budget = f.budget.stat + " <= " + Number(f.budget.limit);
    const std::optional<double> value = Value(f, f.budget.stat);
    std::string result = f.pass ? "pass" : "FAIL";
    if (value && f.budget.stat != "p50" && f.budget.stat != "p99" && f.budget.stat != "p999" &&
        f.budget.stat != "max") {
      result += " (" + f.budget.stat + " " + Number(*value) + ")";
    }
    const bool count = f.unit == "allocations";
    std::snprintf(line, sizeof line, "%-26s %-11s %9s %9s %9s %9s %9s  %-18s %s\n", f.name.c_str(),
                  f.unit.c_str(), count ? "-" : Cell(f, "p50").c_str(),
                  count ? "-" : Cell(f, "p99").c_str(), count ? "-" : Cell(f, "p999").c_str(),
                  count ? Cell(f, "count").c_str() : Cell(f, "max").c_str(),
                  Cell(f, "bare_p99").c_str(), budget.c_str(), result.c_str());
    out << line;
  }
  out << "\n";
  for (const Figure& f : figures) {
    if (!f.note.empty()) out << "  " << f.name << ": " << f.note << "\n";
  }
}

nlohmann::json ToJson(const std::vector<Figure>& figures) {
  nlohmann::json all = nlohmann::json::array();
  for (const Figure& f : figures) {
    nlohmann::json j;
    j["name"] = f.name;
    j["unit"] = f.unit;
    // Statistics to 0.001 of their unit (ratios to 0.0001): the clock's resolution is coarser.
    for (const auto& [k, v] : f.stats) j[k] = std::round(v * 1e3) / 1e3;
    for (const auto& [k, v] : f.extra) j[k] = std::round(v * 1e4) / 1e4;
    for (const auto& [k, v] : f.counts) j[k] = v;
    for (const auto& [k, v] : f.flags) j[k] = v;
    j["budget"] = {{"stat", f.budget.stat}, {"limit", f.budget.limit}};
    j["pass"] = f.pass;
    if (!f.note.empty()) j["note"] = f.note;
    all.push_back(j);
  }
  return all;
}

void Validate(const CheckTimingOptions& o) {
  if (o.decisions < 1) throw CommandError("--decisions: expected a whole number >= 1");
  if (!(o.loop_seconds > 0.0) || o.loop_seconds > 600.0) {
    throw CommandError("--loop-seconds: expected a number of seconds in (0, 600]");
  }
  if (o.dds_steps < 1) throw CommandError("--dds-steps: expected a whole number >= 1");
  if (o.frames < 1) throw CommandError("--frames: expected a whole number >= 1");
  if (o.chunks < 1) throw CommandError("--chunks: expected a whole number >= 1");
  if (o.trial_closes < 1) throw CommandError("--trial-closes: expected a whole number >= 1");
  if (o.domain < 0 || o.domain > 231) {
    throw CommandError("--domain: expected 0..231 (the bare echo uses the next domain)");
  }
  if (!o.robot_netns.empty()) {
    if (o.site.empty()) throw CommandError("--robot-netns: needs --site DIR");
    if (!std::filesystem::exists("/run/netns/" + o.robot_netns)) {
      throw CommandError("--robot-netns '" + o.robot_netns +
                         "': no such network namespace (expected one of `ip netns list`)");
    }
    if (::geteuid() != 0) throw CommandError("--robot-netns: needs root (ip netns exec)");
  }
}

}  // namespace

const std::vector<std::pair<std::string, TimingBudget>>& DefaultTimingBudgets() {
  static const std::vector<std::pair<std::string, TimingBudget>> budgets = {
      {"decision_mig_median", {"p50", 50.0}},
      {"decision_mig_p999", {"p999", 250.0}},
      {"decision_mig_allocations", {"count", 0.0}},
      {"decision_sac_mig_median", {"p50", 50.0}},
      {"decision_sac_mig_p999", {"p999", 250.0}},
      {"decision_sac_mig_allocations", {"count", 0.0}},
      {"decision_ocip_median", {"p50", 50.0}},
      {"decision_ocip_p999", {"p999", 250.0}},
      {"decision_ocip_allocations", {"count", 0.0}},
      {"participant_frame_draw", {"p99", 2.0}},
      {"chunk_commit", {"p99", 20.0}},
      {"trial_close", {"p99", 50.0}},
      {"dds_step_round_trip", {"ratio", 1.5}},
      {"dds_step_round_trip_link", {"ratio", 1.5}},  // only with --robot-netns
      {"dds_step_round_trip_site", {"ratio", 1.5}},  // only with --site
      {"device_loop_period_error", {"ratio", 1.2}},
  };
  return budgets;
}

std::map<std::string, TimingBudget> ParseTimingBudgets(const std::vector<std::string>& overrides) {
  std::map<std::string, TimingBudget> budgets;
  std::string names;
  for (const auto& [name, budget] : DefaultTimingBudgets()) {
    budgets[name] = budget;
    names += (names.empty() ? "" : ", ") + name;
  }
  for (const std::string& item : overrides) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw CommandError("--budget '" + item +
                         "': expected NAME=VALUE, e.g. decision_mig_median=50; names: " + names);
    }
    const std::string name = item.substr(0, eq);
    const std::string text = item.substr(eq + 1);
    const auto found = budgets.find(name);
    if (found == budgets.end()) {
      throw CommandError("--budget '" + item + "': unknown figure '" + name +
                         "'; expected one of: " + names);
    }
    double value = 0.0;
    try {
      std::size_t used = 0;
      value = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      throw CommandError("--budget '" + item + "': expected a number after '=', got '" + text +
                         "'");
    }
    if (!std::isfinite(value) || value < 0.0) {
      throw CommandError("--budget '" + item + "': expected a finite limit >= 0 (in the unit of " +
                         name + "'s " + found->second.stat + ")");
    }
    found->second.limit = value;
  }
  return budgets;
}

int RunCheckTiming(const CheckTimingOptions& options, std::ostream& out) {
  Validate(options);
  const std::map<std::string, TimingBudget> budgets = ParseTimingBudgets(options.budgets);
  // Open the JSON file first, so that a bad path is reported before a minute of measuring.
  std::ofstream json_file;
  if (!options.json_path.empty()) {
    json_file.open(options.json_path);
    if (!json_file) throw CommandError("--json '" + options.json_path + "': cannot write it");
  }
  const auto started = Clock::now();
  std::vector<Figure> figures;
  const auto step = [&](const char* what, auto&& measure) {
    if (Interrupted(options)) return;
    out << "measuring " << what << "...\n" << std::flush;
    measure(options, budgets, &figures);
  };
  step("filter decisions (MIG, SAC + MIG, SAC + OCIP)", check_timing::MeasureDecisionFigures);
  step("participant frame draw", check_timing::MeasureFrameFigure);
  step("chunk commit and trial close", check_timing::MeasureStorageFigures);
  const char* dds_what = "DDS step round trip and bare ping-pong";
  if (!options.site.empty()) {
    dds_what = options.robot_netns.empty()
                   ? "DDS step round trip and bare ping-pong, unsecured and secured"
                   : "DDS step round trip and bare ping-pong, on this host and across the link "
                     "unsecured and secured";
  }
  step(dds_what, check_timing::MeasureDdsFigure);
  step("device loop and bare 1 kHz loop", check_timing::MeasureLoopFigure);
  if (Interrupted(options)) throw CommandError("interrupted before every figure was measured");
  for (Figure& f : figures) Judge(&f);

  double load[3] = {0.0, 0.0, 0.0};
  const bool have_load = getloadavg(load, 3) == 3;
  out << "\n";
  PrintTable(figures, out);
  const auto failed =
      std::count_if(figures.begin(), figures.end(), [](const Figure& f) { return !f.pass; });
  char summary[160];
  std::snprintf(summary, sizeof summary, "%zu figures, %td failed; %.1f s", figures.size(), failed,
                std::chrono::duration<double>(Clock::now() - started).count());
  out << "\n" << summary;
  if (have_load) {
    std::snprintf(summary, sizeof summary, "; load average %.2f %.2f %.2f", load[0], load[1],
                  load[2]);
    out << summary;
  }
  out << "\n";
  if (json_file.is_open()) {
    json_file << ToJson(figures).dump(2) << "\n";
    if (!json_file) throw CommandError("--json '" + options.json_path + "': write failed");
  }
  return failed == 0 ? 0 : 1;
}

int RunDdsEcho(int domain, const std::string& profile, const std::string& participant_profile,
               const std::string& site, int samples, const std::atomic<bool>* interrupted) {
  device::DdsProfile chosen = profile.empty() ? device::DefaultDdsProfile()
                                              : device::DdsProfile{profile, participant_profile};
  if (!site.empty()) {
    const device::SiteProfile secured = device::LoadSiteProfile(site);
    chosen = secured.profile;
    domain = secured.config.domain_id;
  }
  const device::BareEcho echo(chosen, domain, samples);
  while (interrupted == nullptr || !interrupted->load()) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  return 0;
}

}  // namespace hsc::app
