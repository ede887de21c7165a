#include "hsc/app/cli/check_timing_command.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <thread>

#include "hsc/app/cli/device_process.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/timing/decision_timing.hpp"
#include "hsc/base/sha256.hpp"
#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/control/sac_phase_states.hpp"
#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/device/dds/latency_stats.hpp"
#include "hsc/device/dds/round_trip_timing.hpp"
#include "hsc/device/device_command_line.hpp"
#include "hsc/device/loop_timing.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/trial_store.hpp"
#include "hsc/ui/participant_display.hpp"

namespace hsc::app {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

/// One measured figure: its statistics (in `unit`), further values (bare figures, ratio,
/// counts) and its budget.
struct Figure {
  std::string name;
  std::string unit;
  std::vector<std::pair<std::string, double>> stats;         ///< p50, p99, p999, max, count
  std::vector<std::pair<std::string, double>> extra;         ///< bare_p99, ratio, ...
  std::vector<std::pair<std::string, std::int64_t>> counts;  ///< decisions, lost, overruns, ...
  std::vector<std::pair<std::string, bool>> flags;           ///< sched_fifo, mlockall
  TimingBudget budget;
  bool measured = true;  ///< False when the measurement could not run (then it fails).
  bool pass = false;
  std::string note;
};

std::optional<double> Value(const Figure& f, const std::string& key) {
  for (const auto& [k, v] : f.stats)
    if (k == key) return v;
  for (const auto& [k, v] : f.extra)
    if (k == key) return v;
  for (const auto& [k, v] : f.counts)
    if (k == key) return static_cast<double>(v);
  return std::nullopt;
}

void Judge(Figure* f) {
  const std::optional<double> v = Value(*f, f->budget.stat);
  f->pass = f->measured && v.has_value() && std::isfinite(*v) && *v <= f->budget.limit;
}

/// Nearest-rank statistics of durations (reordered in place), scaled by `scale`.
std::vector<std::pair<std::string, double>> Stats(std::vector<double>& values, double scale,
                                                  bool with_p999) {
  device::LatencySummary s = device::Summarize(values);
  std::vector<std::pair<std::string, double>> out = {{"p50", s.p50_us * scale},
                                                     {"p99", s.p99_us * scale}};
  if (with_p999) out.emplace_back("p999", s.p999_us * scale);
  out.emplace_back("max", s.max_us * scale);
  return out;
}

/// A figure of durations measured in µs, reported in ms.
Figure MillisecondFigure(const std::string& name, std::vector<double>& durations_us,
                         std::pair<std::string, std::int64_t> count,
                         const std::map<std::string, TimingBudget>& budgets, std::string note) {
  Figure f;
  f.name = name;
  f.unit = "ms";
  f.stats = Stats(durations_us, 1e-3, false);
  f.counts = {std::move(count)};
  f.budget = budgets.at(name);
  f.note = std::move(note);
  return f;
}

bool Interrupted(const CheckTimingOptions& o) {
  return o.interrupted != nullptr && o.interrupted->load();
}

// --- filter decisions ---------------------------------------------------------------------

core::SharedControlParams Criterion(core::CriterionKind kind) {
  core::SharedControlParams params;
  params.controller = core::NominalControllerDefaults();
  params.criterion.kind = kind;
  params.criterion.mig_nominal = core::MigNominal::kZero;
  return params;
}

void MeasureDecisionFigures(const CheckTimingOptions& o,
                            const std::map<std::string, TimingBudget>& budgets,
                            std::vector<Figure>* figures) {
  const core::SacPhaseStates recorded = core::RecordSacPhaseStates();
  for (const auto& [label, kind] : {std::pair{"mig", core::CriterionKind::kMig},
                                    std::pair{"ocip", core::CriterionKind::kOcip}}) {
    timing::DecisionTiming t =
        timing::MeasureDecisions(Criterion(kind), recorded, static_cast<std::size_t>(o.decisions));
    const auto decisions = static_cast<std::int64_t>(t.durations_us.size());
    const std::string base = std::string("decision_") + label;
    const std::string note = std::to_string(t.durations_us.size()) + " decisions (SAC + " +
                             (kind == core::CriterionKind::kMig ? "MIG" : "OCIP") + ") at " +
                             std::to_string(recorded.states.size()) +
                             " SAC-phase states of 24 swing-ups, replayed in order";
    const auto stats = Stats(t.durations_us, 1.0, true);
    for (const char* suffix : {"_median", "_p999"}) {
      Figure f;
      f.name = base + suffix;
      f.unit = "us";
      f.stats = stats;
      f.counts = {{"decisions", decisions}, {"non_sac", static_cast<std::int64_t>(t.non_sac)}};
      f.budget = budgets.at(f.name);
      f.note = note;
      figures->push_back(f);
    }
    Figure a;
    a.name = base + "_allocations";
    a.unit = "allocations";
    a.counts = {{"count", static_cast<std::int64_t>(t.allocations)}, {"decisions", decisions}};
    a.budget = budgets.at(a.name);
    a.note = "heap allocations inside Decide";
    figures->push_back(a);
  }
}

// --- participant frame --------------------------------------------------------------------

void MeasureFrameFigure(const CheckTimingOptions& o,
                        const std::map<std::string, TimingBudget>& budgets,
                        std::vector<Figure>* figures) {
  const ui::ParticipantDisplay display(ui::DisplayConfig{});
  ui::Image frame = display.MakeFrame();
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(o.frames));
  for (int i = 0; i < o.frames; ++i) {
    ui::ParticipantScreen s;
    s.task.trial_time_s = i / 60.0;
    s.task.x = core::State(std::sin(0.01 * i) * 3.0, 0.0, 4.0 * std::sin(0.003 * i), 0.0);
    const auto begin = Clock::now();
    display.Draw(s, &frame);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - begin).count());
  }
  Figure f = MillisecondFigure("participant_frame_draw", us, {"frames", o.frames}, budgets,
                               "trial screen, " + std::to_string(display.config().width_px) + "x" +
                                   std::to_string(display.config().height_px));
  f.counts.emplace_back("width_px", display.config().width_px);
  f.counts.emplace_back("height_px", display.config().height_px);
  figures->push_back(f);
}

// --- storage ------------------------------------------------------------------------------

/// A scratch folder removed on destruction.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "hsc-check-timing-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw CommandError("cannot create a temporary folder in " +
                         std::filesystem::temp_directory_path().string());
    }
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

storage::SampleRecord FilterSample(std::int64_t i) {
  const double x = static_cast<double>(i);
  storage::SampleRecord s;
  s.t_s = x / 60.0;
  s.theta_rad = std::sin(0.01 * x);
  s.theta_dot_rad_s = std::cos(0.02 * x) * 3.0;
  s.x_c_m = 0.1 * std::sin(0.005 * x);
  s.x_c_dot_m_s = 0.1 * std::cos(0.005 * x);
  s.u_user_m_s2 = std::sin(x) * 7.0;
  s.u_c_m_s2 = std::cos(x) * 5.0;
  s.accepted = i % 4 != 0;
  s.u_applied_m_s2 = s.accepted ? s.u_user_m_s2 : 0.0;
  s.criterion_value = -0.5 + 1e-3 * x;
  s.shadow_accepted = i % 3 == 0;
  s.shadow_value = 1e-3 * x;
  s.handle_force_n = 12.5 * std::sin(0.3 * x);
  return s;
}

storage::DeviceSample DeviceSampleAt(std::int64_t i) {
  const double x = static_cast<double>(i);
  storage::DeviceSample d;
  d.t_s = x / 1000.0;
  d.position_m = static_cast<float>(0.1 * std::sin(0.001 * x));
  d.velocity_m_s = static_cast<float>(0.1 * std::cos(0.001 * x));
  d.acceleration_m_s2 = static_cast<float>(-1e-4 * std::sin(0.001 * x));
  d.force_n = static_cast<float>(5.0 * std::sin(0.01 * x));
  d.u_user_m_s2 = static_cast<float>(0.4 * std::cos(0.01 * x));
  d.flags = static_cast<std::uint32_t>(i % 7);
  return d;
}

/// A study with one participant and a running session, the way the station stores them.
std::int64_t MakeTimingSession(storage::Database& db) {
  const storage::Actor actor{"hsc check-timing", "timing self-test"};
  storage::StudyRecord study;
  study.code = "check-timing";
  study.title = "Timing self-test";
  study.protocol_json = R"({"name": "check-timing", "groups": ["control"]})";
  const storage::StudyRecord stored = db.CreateStudy(study, actor);
  const std::vector<storage::AllocationRow> rows = {{"all", 1, "control"}};
  db.ImportAllocationTable(stored.id, rows, base::Sha256Hex("all,1,control\n"), actor);
  storage::ParticipantRecord p;
  p.study_id = stored.id;
  p.code = "T-001";
  p.sex = "X";
  p.age_band = "18-29";
  p.handedness = "right";
  p.stratum = "all";
  p.consent_version = "timing";
  const storage::ParticipantRecord participant = db.EnrolParticipant(p, actor);
  storage::SessionRecord s;
  s.participant_id = participant.id;
  s.session_number = 1;
  s.operator_name = "hsc check-timing";
  s.station = "check-timing";
  s.software_version = "0.1.0";
  return db.StartSession(s, actor).id;
}

storage::TrialRecord TimingTrial(std::int64_t session_id, int number) {
  storage::TrialRecord t;
  t.session_id = session_id;
  t.set_number = 1;
  t.trial_number = number;
  t.attempt = 1;
  t.assistance = "mig";
  t.shadow_criterion = "ocip";
  t.parameters_json = R"({"t_s": 0.0166667, "duration_s": 30})";
  return t;
}

storage::TrialOutcome TimingOutcome() {
  storage::TrialOutcome o;
  o.status = storage::TrialStatus::kComplete;
  o.metrics.success = 1.0;
  o.metrics.time_to_success_s = 12.5;
  o.metrics.balance_time_s = 0.4;
  o.metrics.rms_error = 0.6;
  o.metrics.ergodic_metric = 0.3;
  o.metrics.pra = 0.25;
  o.metrics.shadow_pra = 0.3;
  o.metrics.actions = 1800;
  o.metrics.rejected_actions = 450;
  o.timing.ticks = 1800;
  o.timing.tick_period_mean_s = 1.0 / 60.0;
  o.actor = {"hsc check-timing", ""};
  return o;
}

void MeasureStorageFigures(const CheckTimingOptions& o,
                           const std::map<std::string, TimingBudget>& budgets,
                           std::vector<Figure>* figures) {
  const ScratchDir dir;
  storage::Database db = storage::Database::Open(dir.path() / "check-timing.db");
  const std::int64_t session = MakeTimingSession(db);
  storage::TrialStore store(db.connection());

  std::vector<storage::SampleRecord> filter;
  for (std::int64_t i = 0; i < 60; ++i) filter.push_back(FilterSample(i));
  std::vector<storage::DeviceSample> device;
  for (std::int64_t i = 0; i < 1000; ++i) device.push_back(DeviceSampleAt(i));

  // Chunk commit: what the writer thread does once a second (encode the device batch, one
  // transaction, fsync), through one long trial.
  std::vector<double> commit_us;
  const std::int64_t trial = store.Begin(TimingTrial(session, 1));
  for (int c = 0; c < o.chunks; ++c) {
    const auto begin = Clock::now();
    const storage::DeviceSampleChunk encoded =
        storage::EncodeDeviceChunk(device, storage::DeviceEncoding::kRawFloat32);
    store.AppendChunk(trial, std::int64_t{c} * 60, filter, &encoded, c);
    commit_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - begin).count());
  }
  store.Finish(trial, TimingOutcome(), 0, 0);

  // Trial close: the last half second of samples, then status, metrics and timing QC.
  std::vector<double> close_us;
  for (int t = 0; t < o.trial_closes; ++t) {
    const std::int64_t id = store.Begin(TimingTrial(session, t + 2));
    const auto begin = Clock::now();
    const storage::DeviceSampleChunk encoded = storage::EncodeDeviceChunk(
        std::span(device).first(500), storage::DeviceEncoding::kRawFloat32);
    store.AppendChunk(id, 0, std::span(filter).first(30), &encoded, 0);
    store.Finish(id, TimingOutcome(), 0, 0);
    close_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - begin).count());
  }

  figures->push_back(MillisecondFigure(
      "chunk_commit", commit_us, {"chunks", o.chunks}, budgets,
      "1 s: 60 filter + 1000 device samples, one transaction, temporary database"));
  figures->push_back(MillisecondFigure("trial_close", close_us, {"trials", o.trial_closes}, budgets,
                                       "last 0.5 s of samples, status, metrics and timing QC"));
}

// --- DDS step round trip ------------------------------------------------------------------

std::string SelfBinary() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) throw CommandError("cannot find this program's own path (/proc/self/exe)");
  return self.string();
}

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

// --- device loop --------------------------------------------------------------------------

void MeasureLoopFigure(const CheckTimingOptions& o,
                       const std::map<std::string, TimingBudget>& budgets,
                       std::vector<Figure>* figures) {
  device::LoopTimingOptions timing;
  timing.seconds = o.loop_seconds;
  timing.block_seconds = std::min(timing.block_seconds, o.loop_seconds);
  timing.unlock_after = true;
  const device::LoopTimingResult r = device::MeasureLoopTiming(timing);
  Figure f;
  f.name = "device_loop_period_error";
  f.unit = "us";
  f.stats = {{"p50", r.device.Quantile(0.5) * 1e6},
             {"p99", r.device.Quantile(0.99) * 1e6},
             {"p999", r.device.Quantile(0.999) * 1e6},
             {"max", r.device.max_s() * 1e6}};
  f.extra = {{"bare_p50", r.bare.Quantile(0.5) * 1e6},
             {"bare_p99", r.bare.Quantile(0.99) * 1e6},
             {"bare_max", r.bare.max_s() * 1e6},
             {"ratio", device::DeviceToBareP99Ratio(r)},
             // The two bare halves against each other: how far the ratio moves by chance.
             {"bare_halves_ratio", device::BareHalvesP99Ratio(r)}};
  f.counts = {{"ticks", static_cast<std::int64_t>(r.device.count())},
              {"overruns", static_cast<std::int64_t>(r.device.overruns())},
              {"bare_overruns", static_cast<std::int64_t>(r.bare.overruns())}};
  f.flags = {{"sched_fifo", r.grant.sched_fifo_granted}, {"mlockall", r.grant.mlockall_granted}};
  f.budget = budgets.at(f.name);
  std::ostringstream note;
  note << "1 kHz, " << o.loop_seconds
       << " s of each in alternating blocks (bare, device, bare); the bare halves' own p99 ratio "
       << "is the noise floor; SCHED_FIFO "
       << (r.grant.sched_fifo_granted ? "granted" : "not granted") << ", mlockall "
       << (r.grant.mlockall_granted ? "granted" : "not granted")
       << "; overruns reported, not gated";
  f.note = note.str();
  figures->push_back(f);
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
}

}  // namespace

const std::vector<std::pair<std::string, TimingBudget>>& DefaultTimingBudgets() {
  static const std::vector<std::pair<std::string, TimingBudget>> budgets = {
      {"decision_mig_median", {"p50", 50.0}},
      {"decision_mig_p999", {"p999", 250.0}},
      {"decision_mig_allocations", {"count", 0.0}},
      {"decision_ocip_median", {"p50", 50.0}},
      {"decision_ocip_p999", {"p999", 250.0}},
      {"decision_ocip_allocations", {"count", 0.0}},
      {"participant_frame_draw", {"p99", 2.0}},
      {"chunk_commit", {"p99", 20.0}},
      {"trial_close", {"p99", 50.0}},
      {"dds_step_round_trip", {"ratio", 1.5}},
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
  step("filter decisions (SAC + MIG, SAC + OCIP)", MeasureDecisionFigures);
  step("participant frame draw", MeasureFrameFigure);
  step("chunk commit and trial close", MeasureStorageFigures);
  step("DDS step round trip and bare ping-pong", MeasureDdsFigure);
  step("device loop and bare 1 kHz loop", MeasureLoopFigure);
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

int RunDdsEcho(int domain, const std::string& profile, int samples,
               const std::atomic<bool>* interrupted) {
  const device::BareEcho echo(
      profile.empty() ? device::DefaultDdsProfile() : device::DdsProfile{profile, ""}, domain,
      samples);
  while (interrupted == nullptr || !interrupted->load()) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  return 0;
}

}  // namespace hsc::app
