#include "hsc/storage/exporter.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/csv_writer.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/record_fields.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> Names(const std::vector<ColumnSpec>& columns) {
  std::vector<std::string> names;
  names.reserve(columns.size());
  for (const ColumnSpec& c : columns) names.push_back(c.name);
  return names;
}

std::string OptionalTime(const std::optional<UtcTime>& time) {
  return time ? base::FormatUtc(*time) : std::string();
}

std::optional<std::int64_t> OptionalBool(const std::optional<bool>& value) {
  if (!value) return std::nullopt;
  return *value ? 1 : 0;
}

// The columns and values of the records come from their field tables (ARCHITECTURE §5,
// record_fields.hpp); a table's csv_name heads its column.
template <typename Record>
ColumnSpec Spec(const Field<Record>& f) {
  return {std::string(f.csv_name()), std::string(f.unit), std::string(f.type),
          std::string(f.description)};
}

template <typename Record, std::size_t N>
std::vector<ColumnSpec> Specs(const std::array<Field<Record>, N>& fields) {
  std::vector<ColumnSpec> specs;
  specs.reserve(N);
  for (const Field<Record>& f : fields) specs.push_back(Spec(f));
  return specs;
}

// Writes one field's value as the export writes that type.
template <typename Record>
void WriteField(CsvWriter& csv, const Field<Record>& f, const Record& record) {
  VisitField(f, record, [&](const auto& v) {
    using T = std::remove_cvref_t<decltype(v)>;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>>) {
      csv.Number(v);
    } else if constexpr (std::is_same_v<T, float>) {
      csv.Number(static_cast<double>(v));
    } else if constexpr (std::is_same_v<T, bool>) {
      csv.Integer(std::int64_t{v ? 1 : 0});
    } else if constexpr (std::is_same_v<T, std::optional<bool>>) {
      csv.Integer(OptionalBool(v));
    } else if constexpr (std::is_same_v<T, std::optional<int>>) {
      csv.Integer(v ? std::optional<std::int64_t>(*v) : std::nullopt);
    } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t> ||
                         std::is_same_v<T, std::uint32_t>) {
      csv.Integer(static_cast<std::int64_t>(v));
    } else if constexpr (std::is_same_v<T, std::string>) {
      csv.Text(v);
    } else if constexpr (std::is_same_v<T, UtcTime>) {
      csv.Text(base::FormatUtc(v));
    } else if constexpr (std::is_same_v<T, std::optional<UtcTime>>) {
      csv.Text(OptionalTime(v));
    } else if constexpr (std::is_same_v<T, core::TrialStatus>) {
      csv.Text(ToString(v));
    } else {
      static_assert(std::is_same_v<T, void>, "a field type the export cannot write");
    }
  });
}

template <typename Record, std::size_t N>
void WriteFields(CsvWriter& csv, const std::array<Field<Record>, N>& fields, const Record& record) {
  for (const Field<Record>& f : fields) WriteField(csv, f, record);
}

// trials.csv: the trial's fields, and the columns the export adds (who, which files).
enum class TrialsExtra {
  kField,
  kParticipant,
  kGroup,
  kSession,
  kSamples,
  kSamplesFile,
  kDeviceFile
};

struct TrialsColumn {
  TrialsExtra extra = TrialsExtra::kField;
  const Field<TrialRecord>* field = nullptr;  // for kField
  ColumnSpec spec;
};

const std::vector<TrialsColumn>& TrialsLayout() {
  static const std::vector<TrialsColumn> layout = [] {
    auto field = [](std::string_view name) {
      const Field<TrialRecord>* f = FindField(kTrialFields, name);
      return TrialsColumn{TrialsExtra::kField, f, Spec(*f)};
    };
    std::vector<TrialsColumn> columns = {
        field("trial_id"),
        {TrialsExtra::kParticipant, nullptr, {"participant", "", "text", "participant pseudonym"}},
        {TrialsExtra::kGroup, nullptr, {"group", "", "text", "allocated group"}},
        {TrialsExtra::kSession,
         nullptr,
         {"session", "", "integer", "session number in the protocol's schedule (1-based)"}},
        field("session_id"),
        field("set_number"),
        field("trial_number"),
        field("attempt"),
        field("assistance"),
        field("shadow_criterion"),
        field("status"),
        field("status_reason"),
        field("started_at"),
        field("ended_at")};
    // The metrics, timing QC and dropped counts: the fields not placed yet, in table order. A
    // field added later (since > 2) goes last, since the export only ever appends columns.
    auto placed = [&](const Field<TrialRecord>& f) {
      if (f.name == "parameters_json") return true;
      return std::any_of(columns.begin(), columns.end(),
                         [&](const TrialsColumn& c) { return c.field == &f; });
    };
    std::vector<const Field<TrialRecord>*> later;
    for (const Field<TrialRecord>& f : kTrialFields) {
      if (placed(f)) continue;
      if (f.since <= 2) {
        columns.push_back({TrialsExtra::kField, &f, Spec(f)});
      } else {
        later.push_back(&f);
      }
    }
    columns.push_back(
        {TrialsExtra::kSamples, nullptr, {"n_samples", "1", "integer", "filter samples stored"}});
    columns.push_back(
        {TrialsExtra::kSamplesFile,
         nullptr,
         {"samples_file", "", "text", "per-tick samples of this trial, relative to this file"}});
    columns.push_back({TrialsExtra::kDeviceFile,
                       nullptr,
                       {"device_file", "", "text",
                        "1 kHz device samples, relative to this file; empty when not exported"}});
    columns.push_back(field("parameters_json"));
    for (const Field<TrialRecord>* f : later) columns.push_back({TrialsExtra::kField, f, Spec(*f)});
    return columns;
  }();
  return layout;
}

nlohmann::json Dictionary(const std::vector<ColumnSpec>& columns, const std::string& description) {
  nlohmann::json list = nlohmann::json::array();
  for (const ColumnSpec& c : columns) {
    list.push_back(
        {{"name", c.name}, {"unit", c.unit}, {"type", c.type}, {"description", c.description}});
  }
  return {{"description", description}, {"columns", list}};
}

}  // namespace

const std::vector<ColumnSpec>& TrialsColumns() {
  static const std::vector<ColumnSpec> columns = [] {
    std::vector<ColumnSpec> specs;
    for (const TrialsColumn& c : TrialsLayout()) specs.push_back(c.spec);
    return specs;
  }();
  return columns;
}

const std::vector<ColumnSpec>& ParticipantsColumns() {
  static const std::vector<ColumnSpec> columns = {
      {"participant", "", "text", "participant pseudonym"},
      {"participant_id", "", "integer", "database id"},
      {"study", "", "text", "study code"},
      {"sex", "", "text", "as recorded at enrolment"},
      {"age_band", "", "text", "age band, e.g. 18-29"},
      {"handedness", "", "text", "dominant hand"},
      {"stratum", "", "text", "randomisation stratum"},
      {"group", "", "text", "allocated group"},
      {"consent_version", "", "text", "version of the consent form signed"},
      {"consent_at", "", "datetime", "consent, ISO 8601 UTC"},
      {"enrolled_at", "", "datetime", "enrolment, ISO 8601 UTC"},
      {"withdrawn_at", "", "datetime", "withdrawal, ISO 8601 UTC; empty when not withdrawn"},
      {"withdrawal_reason", "", "text", "reason given for the withdrawal"},
      {"synthetic_skill", "1", "number",
       "skill in [0, 1] of a simulated participant; empty for people"},
  };
  return columns;
}

const std::vector<ColumnSpec>& SessionsColumns() {
  static const std::vector<ColumnSpec> columns = [] {
    std::vector<ColumnSpec> specs = {
        {"session_id", "", "integer", "database id"},
        {"participant", "", "text", "participant pseudonym"},
        {"session", "", "integer", "session number in the protocol's schedule (1-based)"},
        {"window_start", "", "datetime", "scheduled window opens, ISO 8601 UTC"},
        {"window_end", "", "datetime", "scheduled window closes, ISO 8601 UTC"},
        {"started_at", "", "datetime", "session start, ISO 8601 UTC"},
        {"ended_at", "", "datetime", "session end, ISO 8601 UTC"},
        {"status", "", "text", "running, complete, aborted or incomplete"},
        {"status_reason", "", "text", "why it ended that way"},
        {"operator", "", "text", "operator who ran the session"},
        {"station", "", "text", "station (robot and PC)"},
        {"software_version", "", "text", "HSC Trainer version"},
    };
    for (const ColumnSpec& c : Specs(kSessionSetupFields)) specs.push_back(c);
    return specs;
  }();
  return columns;
}

const std::vector<ColumnSpec>& SampleColumns() {
  static const std::vector<ColumnSpec> columns = Specs(kSampleFields);
  return columns;
}

const std::vector<ColumnSpec>& DeviceSampleColumns() {
  static const std::vector<ColumnSpec> columns = Specs(kDeviceSampleFields);
  return columns;
}

namespace {

// One trial's sample (and device) files, and what writing them gave.
struct TrialFiles {
  const ParticipantRecord* participant = nullptr;
  int session_number = 0;
  TrialRecord trial;
  std::string samples_file;
  std::string device_file;  // empty: not exported
  std::int64_t samples = 0;
  std::int64_t device_samples = 0;
  std::uintmax_t bytes = 0;
  std::int64_t files = 0;
};

// Reads and writes every trial's files on two threads, each with its own read-only connection
// (SampleReader), taking the trials in turn: reading a trial's rows is SQLite's work, formatting
// and writing them about as much again, so on two cores the export takes half the time. The
// files are the same whatever the order. The first error stops both threads and is rethrown.
void WriteTrialFiles(const Database& database, const fs::path& directory,
                     std::vector<TrialFiles>& trials) {
  constexpr unsigned kThreads = 2;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&](SampleReader reader) {
    try {
      for (std::size_t i = next++; i < trials.size() && !failed; i = next++) {
        TrialFiles& files = trials[i];
        const std::vector<SampleRecord> samples = reader.LoadSamples(files.trial.id);
        CsvWriter csv(directory / files.samples_file, Names(SampleColumns()));
        for (const SampleRecord& x : samples) {
          WriteFields(csv, kSampleFields, x);
          csv.EndRow();
        }
        files.bytes += csv.Close();
        ++files.files;
        files.samples = static_cast<std::int64_t>(samples.size());
        if (files.device_file.empty()) continue;
        const std::vector<core::DeviceSample> device = reader.LoadDeviceSamples(files.trial.id);
        CsvWriter device_csv(directory / files.device_file, Names(DeviceSampleColumns()));
        for (const core::DeviceSample& d : device) {
          WriteFields(device_csv, kDeviceSampleFields, d);
          device_csv.EndRow();
        }
        files.bytes += device_csv.Close();
        ++files.files;
        files.device_samples = static_cast<std::int64_t>(device.size());
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  std::vector<SampleReader> readers;  // all opened before any thread starts
  for (unsigned t = 0; t < kThreads; ++t) readers.push_back(database.OpenSampleReader());
  std::vector<std::thread> threads;
  for (SampleReader& reader : readers) threads.emplace_back(work, std::move(reader));
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

ExportSummary ExportStudy(Database& database, std::int64_t study_id, const fs::path& directory,
                          const ExportOptions& options) {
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
  fs::create_directories(directory, error);
  if (error) {
    throw StorageError("cannot create export directory " + directory.string() + ": " +
                       error.message());
  }

  ExportSummary summary;
  auto close = [&](CsvWriter& writer) {
    summary.bytes += writer.Close();
    ++summary.files;
  };

  const std::vector<ParticipantRecord> participants = database.ListParticipants(study_id);
  std::vector<TrialFiles> trial_files;
  CsvWriter participants_csv(directory / "participants.csv", Names(ParticipantsColumns()));
  CsvWriter sessions_csv(directory / "sessions.csv", Names(SessionsColumns()));
  CsvWriter trials_csv(directory / "trials.csv", Names(TrialsColumns()));
  for (const ParticipantRecord& p : participants) {
    participants_csv.Text(p.code)
        .Integer(p.id)
        .Text(study->code)
        .Text(p.sex)
        .Text(p.age_band)
        .Text(p.handedness)
        .Text(p.stratum)
        .Text(p.group_code)
        .Text(p.consent_version)
        .Text(base::FormatUtc(p.consent_at))
        .Text(base::FormatUtc(p.enrolled_at))
        .Text(OptionalTime(p.withdrawn_at))
        .Text(p.withdrawal_reason)
        .Number(p.synthetic_skill);
    participants_csv.EndRow();
    ++summary.participants;

    std::map<int, int> runs;  // session number -> sessions seen with it
    for (const SessionRecord& s : database.ListSessions(p.id)) {
      const int run = ++runs[s.session_number];
      sessions_csv.Integer(s.id)
          .Text(p.code)
          .Integer(s.session_number)
          .Text(OptionalTime(s.window_start))
          .Text(OptionalTime(s.window_end))
          .Text(base::FormatUtc(s.started_at))
          .Text(OptionalTime(s.ended_at))
          .Text(ToString(s.status))
          .Text(s.status_reason)
          .Text(s.operator_name)
          .Text(s.station)
          .Text(s.software_version);
      WriteFields(sessions_csv, kSessionSetupFields, s.setup);
      sessions_csv.EndRow();
      ++summary.sessions;

      const std::string session_dir = "sub-" + p.code + "/ses-" + std::to_string(s.session_number);
      fs::create_directories(directory / session_dir, error);
      if (error) {
        throw StorageError("cannot create export directory " + (directory / session_dir).string() +
                           ": " + error.message());
      }
      for (TrialRecord& t : database.ListTrialsOfSession(s.id)) {
        std::string stem =
            session_dir + "/sub-" + p.code + "_ses-" + std::to_string(s.session_number);
        if (run > 1) stem += "_run-" + std::to_string(run);
        stem += "_set-" + std::to_string(t.set_number) + "_trial-" +
                std::to_string(t.trial_number) + "_att-" + std::to_string(t.attempt);
        TrialFiles& files = trial_files.emplace_back();
        files.participant = &p;
        files.session_number = s.session_number;
        files.trial = std::move(t);
        files.samples_file = stem + "_samples.csv";
        if (options.device_samples) files.device_file = stem + "_device.csv";
      }
    }
  }
  WriteTrialFiles(database, directory, trial_files);
  for (const TrialFiles& files : trial_files) {
    const ParticipantRecord& p = *files.participant;
    const TrialRecord& t = files.trial;
    summary.samples += files.samples;
    summary.device_samples += files.device_samples;
    summary.bytes += files.bytes;
    summary.files += files.files;
    for (const TrialsColumn& c : TrialsLayout()) {
      switch (c.extra) {
        case TrialsExtra::kField:
          WriteField(trials_csv, *c.field, t);
          break;
        case TrialsExtra::kParticipant:
          trials_csv.Text(p.code);
          break;
        case TrialsExtra::kGroup:
          trials_csv.Text(p.group_code);
          break;
        case TrialsExtra::kSession:
          trials_csv.Integer(files.session_number);
          break;
        case TrialsExtra::kSamples:
          trials_csv.Integer(files.samples);
          break;
        case TrialsExtra::kSamplesFile:
          trials_csv.Text(files.samples_file);
          break;
        case TrialsExtra::kDeviceFile:
          trials_csv.Text(files.device_file);
          break;
      }
    }
    trials_csv.EndRow();
    ++summary.trials;
  }
  close(participants_csv);
  close(sessions_csv);
  close(trials_csv);

  nlohmann::json dictionary = {
      {"study", study->code},
      {"protocol_sha256", study->protocol_sha256},
      {"format",
       "RFC 4180 CSV, UTF-8, CRLF line ends, header row; missing values are empty; "
       "times are ISO 8601 UTC"},
      {"files",
       {{"trials.csv", Dictionary(TrialsColumns(), "one row per trial")},
        {"participants.csv", Dictionary(ParticipantsColumns(), "one row per participant")},
        {"sessions.csv", Dictionary(SessionsColumns(), "one row per session")},
        {"*_samples.csv", Dictionary(SampleColumns(), "one row per filter tick of a trial")},
        {"*_device.csv", Dictionary(DeviceSampleColumns(), "one row per 1 kHz device sample")}}}};
  {
    const fs::path file = directory / "data_dictionary.json";
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << dictionary.dump(2) << '\n';
    out.close();
    if (out.fail()) throw StorageError("cannot write export file " + file.string());
    summary.bytes += fs::file_size(file);
    ++summary.files;
  }

  AuditEvent event;
  event.who = options.actor.who.empty() ? "hsc export" : options.actor.who;
  event.why = options.actor.why;
  event.what = "export";
  event.study_id = study_id;
  event.details_json = nlohmann::json{{"directory", directory.string()},
                                      {"trials", summary.trials},
                                      {"device_samples", options.device_samples}}
                           .dump();
  database.AppendEvent(event);
  return summary;
}

}  // namespace hsc::storage
