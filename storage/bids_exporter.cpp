#include "hsc/storage/bids_exporter.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <type_traits>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/csv_writer.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/exporter.hpp"
#include "hsc/storage/json_object.hpp"
#include "hsc/storage/record_fields.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// BIDS writes a missing value as n/a (BIDS 1.9, "Tabular files").
constexpr std::string_view kNa = "n/a";

// What the motion datatype says of a stored field: its channel type, component and tracked
// point. Name, unit and description stay the field table's.
struct ChannelKind {
  std::string_view field;
  std::string_view type;
  std::string_view component;
  std::string_view tracked_point;
};

// The filter tick (kSampleFields): the task's state and inputs, the decision, the handle force.
// The cart moves along x; the pendulum's angle is a joint angle about the cart, its rate an
// angular velocity (GYRO, the type of rad/s); a decision or a criterion value has no unit.
constexpr std::array<ChannelKind, 13> kFilterKinds{{
    {"t_s", "LATENCY", "n/a", "n/a"},
    {"theta_rad", "JNTANG", "n/a", "pendulum"},
    {"theta_dot_rad_s", "GYRO", "n/a", "pendulum"},
    {"x_c_m", "POS", "x", "cart"},
    {"x_c_dot_m_s", "VEL", "x", "cart"},
    {"u_user_m_s2", "ACCEL", "x", "cart"},
    {"u_c_m_s2", "ACCEL", "x", "cart"},
    {"u_applied_m_s2", "ACCEL", "x", "cart"},
    {"accepted", "MISC", "n/a", "n/a"},
    {"criterion_value", "MISC", "n/a", "n/a"},
    {"shadow_accepted", "MISC", "n/a", "n/a"},
    {"shadow_value", "MISC", "n/a", "n/a"},
    {"handle_force_n", "MISC", "x", "handle"},
}};

// The 1 kHz device sample (kDeviceSampleFields): the handle along the task axis, the force on
// it (MISC: the motion datatype has no force type), the input derived from it, the flags.
constexpr std::array<ChannelKind, 7> kDeviceKinds{{
    {"t_s", "LATENCY", "n/a", "n/a"},
    {"position_m", "POS", "x", "handle"},
    {"velocity_m_s", "VEL", "x", "handle"},
    {"acceleration_m_s2", "ACCEL", "x", "handle"},
    {"force_n", "MISC", "x", "handle"},
    {"u_user_m_s2", "ACCEL", "x", "cart"},
    {"flags", "MISC", "n/a", "n/a"},
}};

// A field's unit as BIDS writes it: n/a for a dimensionless value or a code.
std::string BidsUnits(std::string_view unit) {
  return unit.empty() || unit == "1" ? std::string(kNa) : std::string(unit);
}

template <typename Record, std::size_t N, std::size_t M>
std::vector<BidsChannel> Channels(const std::array<Field<Record>, N>& fields,
                                  const std::array<ChannelKind, M>& kinds) {
  static_assert(N == M, "every stored field is a channel, and only those");
  std::vector<BidsChannel> channels;
  for (const Field<Record>& f : fields) {
    const auto kind = std::find_if(kinds.begin(), kinds.end(),
                                   [&](const ChannelKind& k) { return k.field == f.name; });
    if (kind == kinds.end()) {
      throw std::logic_error("field " + std::string(f.name) + " has no BIDS channel kind");
    }
    channels.push_back({std::string(f.csv_name()), std::string(kind->component),
                        std::string(kind->type), std::string(kind->tracked_point),
                        BidsUnits(f.unit), std::string(f.description)});
  }
  return channels;
}

// A TSV cell: no quoting exists in BIDS TSV, so a tab or line end inside a text becomes a space.
std::string TsvText(std::string_view text) {
  if (text.empty()) return std::string(kNa);
  std::string out(text);
  std::replace_if(
      out.begin(), out.end(), [](char c) { return c == '\t' || c == '\n' || c == '\r'; }, ' ');
  return out;
}

std::string TsvNumber(std::optional<double> value) {
  return value ? ShortestDouble(*value) : std::string(kNa);
}

std::string TsvTime(const std::optional<UtcTime>& time) {
  return time ? base::FormatUtc(*time) : std::string(kNa);
}

// One field's value as a TSV cell.
template <typename Record>
std::string Cell(const Field<Record>& f, const Record& record) {
  return VisitField(f, record, [](const auto& v) -> std::string {
    using T = std::remove_cvref_t<decltype(v)>;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>>) {
      return TsvNumber(v);
    } else if constexpr (std::is_same_v<T, float>) {
      return ShortestDouble(static_cast<double>(v));
    } else if constexpr (std::is_same_v<T, bool>) {
      return v ? "1" : "0";
    } else if constexpr (std::is_same_v<T, std::optional<bool>>) {
      return v ? (*v ? "1" : "0") : std::string(kNa);
    } else if constexpr (std::is_same_v<T, std::optional<int>>) {
      return v ? std::to_string(*v) : std::string(kNa);
    } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t> ||
                         std::is_same_v<T, std::uint32_t>) {
      return std::to_string(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      return TsvText(v);
    } else if constexpr (std::is_same_v<T, UtcTime>) {
      return base::FormatUtc(v);
    } else if constexpr (std::is_same_v<T, std::optional<UtcTime>>) {
      return TsvTime(v);
    } else if constexpr (std::is_same_v<T, core::TrialStatus>) {
      return std::string(ToString(v));
    } else {
      static_assert(std::is_same_v<T, void>, "a field type the BIDS export cannot write");
    }
  });
}

// The files of the export, each written whole; counts what it wrote.
class Files {
 public:
  explicit Files(fs::path root) : root_(std::move(root)) {}

  void Write(const std::string& relative, const std::string& text) {
    const fs::path file = root_ / relative;
    std::error_code error;
    fs::create_directories(file.parent_path(), error);
    if (error) {
      throw StorageError("cannot create export directory " + file.parent_path().string() + ": " +
                         error.message());
    }
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (out.fail()) throw StorageError("cannot write export file " + file.string());
    bytes_ += text.size();
    ++files_;
  }
  void Json(const std::string& relative, const json& j) { Write(relative, j.dump(2) + "\n"); }

  std::int64_t files() const { return files_; }
  std::uintmax_t bytes() const { return bytes_; }

 private:
  fs::path root_;
  std::int64_t files_ = 0;
  std::uintmax_t bytes_ = 0;
};

// A TSV table: a header row (none for _motion.tsv), tab-separated cells, LF line ends.
class Tsv {
 public:
  explicit Tsv(const std::vector<std::string>& header) : columns_(header.size()) {
    if (!header.empty()) Row(header);
  }
  void Row(const std::vector<std::string>& cells) {
    if (columns_ != 0 && cells.size() != columns_) {
      throw std::logic_error("a TSV row of " + std::to_string(cells.size()) + " cells, expected " +
                             std::to_string(columns_));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i > 0) text_.push_back('\t');
      text_ += cells[i];
    }
    text_.push_back('\n');
  }
  const std::string& text() const { return text_; }

 private:
  std::size_t columns_;
  std::string text_;
};

json ColumnJson(std::string_view description, std::string_view unit) {
  json c = {{"Description", std::string(description)}};
  if (!unit.empty() && unit != "1") c["Units"] = std::string(unit);
  return c;
}

std::string ChannelsTsv(const std::vector<BidsChannel>& channels, double sampling_frequency_hz) {
  Tsv tsv(
      {"name", "component", "type", "tracked_point", "units", "sampling_frequency", "description"});
  for (const BidsChannel& c : channels) {
    tsv.Row({c.name, c.component, c.type, c.tracked_point, c.units,
             ShortestDouble(sampling_frequency_hz), TsvText(c.description)});
  }
  return tsv.text();
}

// The sample period of a trial's filter ticks: the metrics' sample period in its parameters
// (one metric sample per filter tick, storage/README.md), else the samples' own spacing.
std::optional<double> FilterPeriod(const json& parameters, const std::vector<SampleRecord>& x) {
  const json* metrics = parameters.contains("metrics") ? &parameters["metrics"] : nullptr;
  if (metrics && metrics->is_object() && metrics->contains("sample_period_s") &&
      (*metrics)["sample_period_s"].is_number() &&
      (*metrics)["sample_period_s"].get<double>() > 0) {
    return (*metrics)["sample_period_s"].get<double>();
  }
  if (x.size() >= 2 && x[1].t_s > x[0].t_s) return x[1].t_s - x[0].t_s;
  return std::nullopt;
}

// The median spacing of sample times (the device's tick; float32 offsets jitter its last bits).
double MedianSpacing(const std::vector<core::DeviceSample>& d) {
  std::vector<double> gaps;
  for (std::size_t i = 1; i < d.size(); ++i) gaps.push_back(d[i].time_s - d[i - 1].time_s);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2),
                   gaps.end());
  return gaps[gaps.size() / 2];
}

json ChannelCounts(const std::vector<BidsChannel>& channels) {
  json counts = {{"MotionChannelCount", channels.size()}};
  std::set<std::string> points;
  for (const BidsChannel& c : channels) {
    const std::string key = c.type + "ChannelCount";
    counts[key] = counts.value(key, 0) + 1;
    if (c.tracked_point != kNa) points.insert(c.tracked_point);
  }
  counts["TrackedPointsCount"] = points.size();
  return counts;
}

// How the hybrid shared-control filter decided, for the sidecars: the criterion applied, the
// shadow, what a rejection does, and every parameter of the trial (BIDS "SoftwareFilters": the
// filter is software acting on the participant's input; see storage/README.md, "BIDS export").
json FilterJson(const TrialRecord& t, const json& parameters) {
  json filter = {
      {"Description",
       "Hybrid shared control: every filter tick the applied criterion judges the participant's "
       "input u_user_m_s2. Accepted (channel accepted = 1): u_applied_m_s2 = u_user_m_s2, "
       "saturated. Rejected (accepted = 0): the robot holds the handle's velocity against the "
       "input and u_applied_m_s2 is 0, or the controller's u_c_m_s2 in the replace variant "
       "(Parameters.filter.on_reject). criterion_value is the applied criterion's value (MIG: "
       "accept when <= 0); shadow_accepted and shadow_value are a second criterion evaluated "
       "on the same input and never applied. Each run of rejected ticks is a 'rejection' event "
       "in the run's _events.tsv."},
      {"Assistance", t.assistance},
      {"ShadowCriterion", t.shadow_criterion.empty() ? std::string(kNa) : t.shadow_criterion}};
  filter["Parameters"] = parameters;
  return {{"HybridSharedControl", filter}};
}

// Maximal runs of ticks where `rejected(i)` holds, as (onset, duration) in seconds, the onset
// counted from `t0_s`.
template <typename Rejected>
std::vector<std::pair<double, double>> Runs(const std::vector<SampleRecord>& x, double t0_s,
                                            double period_s, Rejected rejected) {
  std::vector<std::pair<double, double>> runs;
  for (std::size_t i = 0; i < x.size();) {
    if (!rejected(x[i])) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < x.size() && rejected(x[end])) ++end;
    runs.emplace_back(x[i].t_s - t0_s, static_cast<double>(end - i) * period_s);
    i = end;
  }
  return runs;
}

struct TsvEvent {
  double onset_s;
  double duration_s;
  std::string trial_type;
};

// The run's events: the trial, its swing-up (until the first tick in the success region), and
// each run of rejected ticks of the applied and of the shadow criterion. As BIDS counts onsets
// from the first data point, they are seconds since the run's first filter tick (t_s of its
// first row; the trial's own clock is the LATENCY channel t_s).
std::vector<TsvEvent> TrialEvents(const TrialRecord& t, const std::vector<SampleRecord>& x,
                                  double period_s) {
  const double t0_s = x.front().t_s;
  std::vector<TsvEvent> events;
  events.push_back({0.0, static_cast<double>(x.size()) * period_s, "trial"});
  if (t.metrics && t.metrics->success) {
    events.push_back({0.0, std::max(0.0, t.metrics->time_to_success_s - t0_s), "swing_up"});
  }
  const auto rejected = [](const SampleRecord& s) { return !s.accepted; };
  const auto shadow_rejected = [](const SampleRecord& s) {
    return s.shadow_accepted.has_value() && !*s.shadow_accepted;
  };
  for (const auto& run : Runs(x, t0_s, period_s, rejected)) {
    events.push_back({run.first, run.second, "rejection"});
  }
  for (const auto& run : Runs(x, t0_s, period_s, shadow_rejected)) {
    events.push_back({run.first, run.second, "shadow_rejection"});
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const TsvEvent& a, const TsvEvent& b) { return a.onset_s < b.onset_s; });
  return events;
}

json EventsJson() {
  return {
      {"onset",
       {{"Description",
         "start of the event, seconds since the run's first filter tick (the first row of its "
         "tracksys-filter _motion.tsv; add that row's t_s for the trial's clock, the LATENCY "
         "channel of both tracking systems)"},
        {"Units", "s"}}},
      {"duration", {{"Description", "length of the event"}, {"Units", "s"}}},
      {"trial_type",
       {{"Description", "what happened"},
        {"Levels",
         {{"trial", "the trial: its filter ticks, each one sample period long"},
          {"swing_up",
           "from the first filter tick until the first tick in the success region (only in "
           "trials that reached it; ends at time_to_success_s on the trial's clock)"},
          {"rejection",
           "consecutive filter ticks whose input the applied criterion rejected (accepted = 0): "
           "the robot resisted the participant's input"},
          {"shadow_rejection",
           "consecutive filter ticks whose input the shadow criterion would have rejected "
           "(shadow_accepted = 0); never applied"}}}}}};
}

// The trial fields in scans.tsv: each but the parameters (in _motion.json) and the start (its
// acq_time).
bool InScans(const Field<TrialRecord>& f) {
  return f.name != "parameters_json" && f.name != "started_at";
}

std::vector<std::string> ScansHeader() {
  std::vector<std::string> header = {"filename", "acq_time", "tracksys"};
  for (const Field<TrialRecord>& f : kTrialFields) {
    if (InScans(f)) header.emplace_back(f.csv_name());
  }
  return header;
}

json ScansJson() {
  json j = {{"filename", {{"Description", "the run's _motion.tsv, relative to the session"}}},
            {"acq_time", {{"Description", "trial start, ISO 8601 UTC"}}},
            {"tracksys",
             {{"Description", "tracking system of the file"},
              {"Levels",
               {{"filter", "one sample per filter tick (the task's state, inputs and decision)"},
                {"device", "the robot's 1 kHz samples"}}}}}};
  for (const Field<TrialRecord>& f : kTrialFields) {
    if (InScans(f)) j[std::string(f.csv_name())] = ColumnJson(f.description, f.unit);
  }
  return j;
}

// sessions.tsv: a BIDS session is a session number of the protocol's schedule; a number run
// again after an incomplete try holds the trials of every try, and its row describes the last.
std::vector<std::string> SessionsHeader() {
  std::vector<std::string> header = {"session_id",    "acq_time", "tries",   "status",
                                     "status_reason", "operator", "station", "software_version"};
  for (const Field<SessionSetup>& f : kSessionSetupFields) header.emplace_back(f.csv_name());
  return header;
}

json SessionsJson() {
  json j = {
      {"session_id", {{"Description", "ses-<n>, n the session number in the protocol's schedule"}}},
      {"acq_time", {{"Description", "start of the session's first try, ISO 8601 UTC"}}},
      {"tries",
       {{"Description",
         "times the session was started (a try that ended incomplete is run "
         "again); the runs hold the trials of every try"}}}};
  for (const ColumnSpec& c : SessionsColumns()) {
    for (const char* name :
         {"status", "status_reason", "operator", "station", "software_version"}) {
      if (c.name == name) j[c.name] = ColumnJson(c.description + " (the last try)", c.unit);
    }
  }
  for (const Field<SessionSetup>& f : kSessionSetupFields) {
    j[std::string(f.csv_name())] =
        ColumnJson(std::string(f.description) + " (the last try)", f.unit);
  }
  return j;
}

// participants.tsv: the BIDS label, then the participant's columns that describe the person
// (pseudonym, group, sex, age band, handedness, synthetic skill), as the CSV export names them.
constexpr std::array<std::string_view, 6> kParticipantsTsvColumns = {
    "participant", "group", "sex", "age_band", "handedness", "synthetic_skill"};

std::string ParticipantCell(const ParticipantRecord& p, std::string_view column) {
  if (column == "participant") return TsvText(p.code);
  if (column == "group") return TsvText(p.group_code);
  if (column == "sex") return TsvText(p.sex);
  if (column == "age_band") return TsvText(p.age_band);
  if (column == "handedness") return TsvText(p.handedness);
  return TsvNumber(p.synthetic_skill);
}

json ParticipantsJson() {
  json j = {
      {"participant_id", {{"Description", "sub-<label>: the pseudonym without '-' and '_'"}}}};
  for (const ColumnSpec& c : ParticipantsColumns()) {
    if (std::find(kParticipantsTsvColumns.begin(), kParticipantsTsvColumns.end(), c.name) !=
        kParticipantsTsvColumns.end()) {
      j[c.name] = ColumnJson(c.description, c.unit);
    }
  }
  return j;
}

std::string Readme(const StudyRecord& study, bool device_samples) {
  std::string text;
  text += "# " + (study.title.empty() ? study.code : study.title) + "\n\n";
  text += "Study `" + study.code + "` of HSC Trainer, exported as a BIDS " +
          std::string(kBidsVersion) + " dataset of the motion datatype (protocol SHA-256 " +
          study.protocol_sha256 + ").\n\n";
  text +=
      "Participants held the handle of an upper-limb admittance robot (NACT-3D) and moved it "
      "left and right to move a simulated cart, with the goal of swinging a pendulum on the "
      "cart up and balancing it upright (task `cartpendulum`). While a hybrid shared-control "
      "filter was engaged, the robot resisted each input its task criterion rejected.\n\n";
  text +=
      "Each trial attempt is one run of a session: `motion/*_tracksys-filter_motion.tsv` holds "
      "one row per filter tick (pendulum angle and rate, cart position and velocity, the "
      "participant's, the controller's and the applied input, the decision, the handle force)";
  text += device_samples ? "; `*_tracksys-device_motion.tsv` the robot's 1 kHz samples of the "
                           "handle. "
                         : ". The robot's 1 kHz samples were not exported. ";
  text +=
      "`_channels.tsv` describes each column, `_motion.json` the sampling, the trial and the "
      "filter (SoftwareFilters.HybridSharedControl, with every parameter of the trial), and "
      "`_events.tsv` the trial, its swing-up and every rejection. The session's "
      "`_scans.tsv` says which set, trial and attempt each run is, with its status and "
      "metrics. Participants are pseudonymous; a simulated participant has a synthetic_skill.\n";
  return text;
}

}  // namespace

const std::vector<BidsChannel>& BidsFilterChannels() {
  static const std::vector<BidsChannel> channels = Channels(kSampleFields, kFilterKinds);
  return channels;
}

const std::vector<BidsChannel>& BidsDeviceChannels() {
  static const std::vector<BidsChannel> channels = Channels(kDeviceSampleFields, kDeviceKinds);
  return channels;
}

std::string BidsLabel(std::string_view code) {
  std::string label;
  for (char c : code) {
    if (std::isalnum(static_cast<unsigned char>(c))) label.push_back(c);
  }
  return label;
}

BidsExportSummary ExportBids(Database& database, std::int64_t study_id, const fs::path& directory,
                             const BidsExportOptions& options) {
  std::optional<StudyRecord> study;
  for (const StudyRecord& s : database.ListStudies()) {
    if (s.id == study_id) study = s;
  }
  if (!study) throw std::invalid_argument("study " + std::to_string(study_id) + " does not exist");
  std::error_code error;
  if (fs::exists(directory, error) && !fs::is_empty(directory, error)) {
    throw std::invalid_argument("export directory " + directory.string() +
                                " is not empty; expected a new or empty directory");
  }
  const std::vector<ParticipantRecord> participants = database.ListParticipants(study_id);
  std::map<std::string, std::string> labels;  // label -> code
  for (const ParticipantRecord& p : participants) {
    const std::string label = BidsLabel(p.code);
    if (label.empty() || !labels.emplace(label, p.code).second) {
      throw std::invalid_argument("participant codes '" + p.code + "'" +
                                  (label.empty() ? std::string() : " and '" + labels[label] + "'") +
                                  " give the BIDS label '" + label +
                                  "'; expected codes whose letters and digits differ");
    }
  }
  fs::create_directories(directory, error);
  if (error) {
    throw StorageError("cannot create export directory " + directory.string() + ": " +
                       error.message());
  }

  BidsExportSummary summary;
  Files files(directory);
  const std::string task = "task-" + std::string(kBidsTask);

  Tsv participants_tsv([] {
    std::vector<std::string> header = {"participant_id"};
    for (std::string_view c : kParticipantsTsvColumns) header.emplace_back(c);
    return header;
  }());
  for (const ParticipantRecord& p : participants) {
    const std::string sub = "sub-" + BidsLabel(p.code);
    std::vector<std::string> row = {sub};
    for (std::string_view c : kParticipantsTsvColumns) row.push_back(ParticipantCell(p, c));
    participants_tsv.Row(row);
    ++summary.subjects;

    // The database sessions of each session number, in the order they were started.
    std::map<int, std::vector<SessionRecord>> numbers;
    for (const SessionRecord& s : database.ListSessions(p.id)) {
      numbers[s.session_number].push_back(s);
    }
    Tsv sessions_tsv(SessionsHeader());
    for (const auto& [number, tries] : numbers) {
      const std::string ses = "ses-" + std::to_string(number);
      const SessionRecord& last = tries.back();
      std::vector<std::string> row = {ses,
                                      base::FormatUtc(tries.front().started_at),
                                      std::to_string(tries.size()),
                                      ToString(last.status),
                                      TsvText(last.status_reason),
                                      TsvText(last.operator_name),
                                      TsvText(last.station),
                                      TsvText(last.software_version)};
      for (const Field<SessionSetup>& f : kSessionSetupFields) row.push_back(Cell(f, last.setup));
      sessions_tsv.Row(row);
      ++summary.sessions;

      const std::string session_dir = sub + "/" + ses;
      Tsv scans_tsv(ScansHeader());
      int run = 0;
      for (const SessionRecord& s : tries) {
        for (const TrialRecord& t : database.ListTrialsOfSession(s.id)) {
          const std::vector<SampleRecord> samples = database.LoadSamples(t.id);
          json parameters = json::object();
          if (IsJsonObject(t.parameters_json)) parameters = json::parse(t.parameters_json);
          const std::optional<double> period_s = FilterPeriod(parameters, samples);
          if (samples.empty() || !period_s) {
            ++summary.trials_without_samples;
            continue;
          }
          ++run;
          // BIDS 1.9 orders the entities sub, ses, task, tracksys, run; the events have no
          // tracksys.
          const std::string prefix = sub + "_" + ses + "_" + task;
          const std::string run_entity = "_run-" + std::to_string(run);
          const std::string trial_text =
              "Set " + std::to_string(t.set_number) + ", trial " + std::to_string(t.trial_number) +
              ", attempt " + std::to_string(t.attempt) + " of session " + std::to_string(number) +
              "; assistance " + t.assistance + "; " + std::string(ToString(t.status)) + ".";
          auto sidecar = [&](const std::string& system_name, const std::vector<BidsChannel>& ch,
                             double frequency_hz, double effective_hz, double duration_s) {
            json j = {{"TaskName", std::string(kBidsTask)},
                      {"TaskDescription",
                       "Swing the pendulum up and balance it upright by moving the robot's "
                       "handle, which moves the cart. " +
                           trial_text},
                      {"Instructions",
                       "Move the handle left and right to swing the pendulum up, then keep it "
                       "balanced upright."},
                      {"TrackingSystemName", system_name},
                      {"ManufacturersModelName", "NACT-3D"},
                      {"SoftwareVersions",
                       s.software_version.empty() ? std::string(kNa) : s.software_version},
                      {"SamplingFrequency", frequency_hz},
                      {"RecordingDuration", duration_s},
                      {"RecordingType", "continuous"},
                      {"MissingValues", std::string(kNa)},
                      {"SoftwareFilters", FilterJson(t, parameters)}};
            if (effective_hz > 0) j["SamplingFrequencyEffective"] = effective_hz;
            j.update(ChannelCounts(ch));
            return j;
          };
          auto effective = [](double first_s, double last_s, std::size_t n) {
            return n >= 2 && last_s > first_s ? static_cast<double>(n - 1) / (last_s - first_s)
                                              : 0.0;
          };

          // The filter ticks.
          {
            const std::string name = prefix + "_tracksys-filter" + run_entity;
            const std::string base = session_dir + "/motion/" + name;
            Tsv motion({});
            for (const SampleRecord& x : samples) {
              std::vector<std::string> cells;
              for (const Field<SampleRecord>& f : kSampleFields) cells.push_back(Cell(f, x));
              motion.Row(cells);
            }
            const double frequency_hz = 1.0 / *period_s;
            files.Write(base + "_motion.tsv", motion.text());
            files.Write(base + "_channels.tsv", ChannelsTsv(BidsFilterChannels(), frequency_hz));
            files.Json(base + "_motion.json",
                       sidecar("HSC Trainer filter ticks", BidsFilterChannels(), frequency_hz,
                               effective(samples.front().t_s, samples.back().t_s, samples.size()),
                               static_cast<double>(samples.size()) * *period_s));
            std::vector<std::string> row = {"motion/" + name + "_motion.tsv",
                                            base::FormatUtc(t.started_at), "filter"};
            for (const Field<TrialRecord>& f : kTrialFields) {
              if (InScans(f)) row.push_back(Cell(f, t));
            }
            scans_tsv.Row(row);
            summary.samples += static_cast<std::int64_t>(samples.size());
          }

          // The robot's 1 kHz samples.
          if (options.device_samples) {
            const std::vector<core::DeviceSample> device = database.LoadDeviceSamples(t.id);
            if (device.size() >= 2) {
              const std::string name = prefix + "_tracksys-device" + run_entity;
              const std::string base = session_dir + "/motion/" + name;
              Tsv motion({});
              for (const core::DeviceSample& d : device) {
                std::vector<std::string> cells;
                for (const Field<core::DeviceSample>& f : kDeviceSampleFields) {
                  cells.push_back(Cell(f, d));
                }
                motion.Row(cells);
              }
              const double tick_s = MedianSpacing(device);
              const double frequency_hz = std::round(1.0 / tick_s);
              files.Write(base + "_motion.tsv", motion.text());
              files.Write(base + "_channels.tsv", ChannelsTsv(BidsDeviceChannels(), frequency_hz));
              files.Json(
                  base + "_motion.json",
                  sidecar("NACT-3D device loop", BidsDeviceChannels(), frequency_hz,
                          effective(device.front().time_s, device.back().time_s, device.size()),
                          static_cast<double>(device.size()) / frequency_hz));
              std::vector<std::string> row = {"motion/" + name + "_motion.tsv",
                                              base::FormatUtc(t.started_at), "device"};
              for (const Field<TrialRecord>& f : kTrialFields) {
                if (InScans(f)) row.push_back(Cell(f, t));
              }
              scans_tsv.Row(row);
              summary.device_samples += static_cast<std::int64_t>(device.size());
            }
          }

          // The run's events.
          Tsv events({"onset", "duration", "trial_type"});
          for (const TsvEvent& e : TrialEvents(t, samples, *period_s)) {
            events.Row({ShortestDouble(e.onset_s), ShortestDouble(e.duration_s), e.trial_type});
            ++summary.events;
          }
          files.Write(session_dir + "/motion/" + prefix + run_entity + "_events.tsv",
                      events.text());
          ++summary.runs;
        }
      }
      if (run > 0) {
        files.Write(session_dir + "/" + sub + "_" + ses + "_scans.tsv", scans_tsv.text());
        files.Json(session_dir + "/" + sub + "_" + ses + "_scans.json", ScansJson());
      }
    }
    if (!numbers.empty()) {
      files.Write(sub + "/" + sub + "_sessions.tsv", sessions_tsv.text());
      files.Json(sub + "/" + sub + "_sessions.json", SessionsJson());
    }
  }
  files.Write("participants.tsv", participants_tsv.text());
  files.Json("participants.json", ParticipantsJson());
  files.Json(task + "_events.json", EventsJson());

  files.Json("dataset_description.json",
             {{"Name", study->title.empty() ? study->code : study->title},
              {"BIDSVersion", std::string(kBidsVersion)},
              {"DatasetType", "raw"},
              {"Authors", options.authors},
              {"GeneratedBy",
               json::array({{{"Name", "HSC Trainer"},
                             {"Description", "hsc export --bids of study " + study->code}}})}});
  files.Write("README", Readme(*study, options.device_samples));
  const std::string today = base::FormatUtc(base::NowUtc()).substr(0, 10);
  files.Write("CHANGES", "1.0.0 " + today + "\n  - Exported by hsc export --bids from study " +
                             study->code + ".\n");

  summary.files = files.files();
  summary.bytes = files.bytes();

  AuditEvent event;
  event.who = options.actor.who.empty() ? "hsc export" : options.actor.who;
  event.why = options.actor.why;
  event.what = "export";
  event.study_id = study_id;
  event.details_json = json{{"directory", directory.string()},
                            {"format", "bids"},
                            {"runs", summary.runs},
                            {"device_samples", options.device_samples}}
                           .dump();
  database.AppendEvent(event);
  return summary;
}

}  // namespace hsc::storage
