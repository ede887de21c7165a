#include "hsc/storage/exporter.hpp"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/csv_writer.hpp"
#include "hsc/storage/database.hpp"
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
  static const std::vector<ColumnSpec> columns = {
      {"trial_id", "", "integer", "database id of the trial"},
      {"participant", "", "text", "participant pseudonym"},
      {"group", "", "text", "allocated group"},
      {"session", "", "integer", "session number in the protocol's schedule (1-based)"},
      {"session_id", "", "integer", "database id of the session (sessions.csv)"},
      {"set", "", "integer", "set number within the session (1-based)"},
      {"trial", "", "integer", "trial number within the set (1-based)"},
      {"attempt", "", "integer",
       "1 for the first try of this trial, 2 after an abort and repeat, ..."},
      {"assistance", "", "text", "assistance mode applied: none, mig, ocip, ..."},
      {"shadow_criterion", "", "text", "criterion evaluated but never applied; empty when none"},
      {"status", "", "text", "running, complete, aborted or incomplete"},
      {"status_reason", "", "text", "why an aborted or incomplete trial ended"},
      {"started_at", "", "datetime", "trial start, ISO 8601 UTC"},
      {"ended_at", "", "datetime", "trial end, ISO 8601 UTC; empty when it never ended"},
      {"success", "1", "boolean", "1 when the success region was reached at least once"},
      {"time_to_success_s", "s", "number",
       "first time in the success region; the trial duration if never"},
      {"balance_time_s", "s", "number", "total time in the success region"},
      {"rms_error", "1", "number", "sqrt(mean theta^2) / pi (theta wrapped)"},
      {"ergodic_metric", "1", "number",
       "ergodic metric of the (theta, theta_dot) trajectory against the upright goal"},
      {"pra", "1", "number",
       "rejected actions / actions of the applied criterion; empty when none ran"},
      {"shadow_pra", "1", "number", "the same for the shadow criterion (never applied)"},
      {"actions", "1", "number", "samples with |u_user| above the dead-band"},
      {"rejected_actions", "1", "number", "actions the applied criterion rejected"},
      {"ticks", "1", "number", "filter ticks run"},
      {"tick_period_mean_s", "s", "number", "mean filter tick period"},
      {"tick_jitter_p99_s", "s", "number", "99th percentile of |period - t_s|"},
      {"tick_jitter_max_s", "s", "number", "largest |period - t_s|"},
      {"overruns", "1", "number", "ticks that missed their deadline"},
      {"device_round_trip_p99_s", "s", "number", "99th percentile app-device round trip"},
      {"samples_dropped", "1", "integer",
       "filter samples lost to a full hand-off queue (should be 0)"},
      {"device_samples_dropped", "1", "integer",
       "device samples lost to a full hand-off queue (should be 0)"},
      {"n_samples", "1", "integer", "filter samples stored"},
      {"samples_file", "", "text", "per-tick samples of this trial, relative to this file"},
      {"device_file", "", "text",
       "1 kHz device samples, relative to this file; empty when not exported"},
      {"parameters_json", "", "text",
       "every task, controller and metric parameter of the trial, as JSON"},
  };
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
  static const std::vector<ColumnSpec> columns = {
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
      {"arm_mass_kg", "kg", "number", "arm mass used for the admittance model"},
      {"shoulder_x_m", "m", "number", "shoulder position in the robot frame, x"},
      {"shoulder_y_m", "m", "number", "shoulder position in the robot frame, y"},
      {"shoulder_z_m", "m", "number", "shoulder position in the robot frame, z"},
      {"limit_left_m", "m", "number", "handle workspace limit, left"},
      {"limit_right_m", "m", "number", "handle workspace limit, right"},
      {"k_cart", "1", "number", "cart metres per handle metre"},
      {"setup_json", "", "text", "further setup values, as JSON"},
  };
  return columns;
}

const std::vector<ColumnSpec>& SampleColumns() {
  static const std::vector<ColumnSpec> columns = {
      {"t_s", "s", "number", "time since trial start"},
      {"theta_rad", "rad", "number", "pendulum angle, 0 upright, wrapped to (-pi, pi]"},
      {"theta_dot_rad_s", "rad/s", "number", "pendulum angular velocity"},
      {"x_c_m", "m", "number", "cart position"},
      {"x_c_dot_m_s", "m/s", "number", "cart velocity"},
      {"u_user_m_s2", "m/s^2", "number", "participant's input (cart acceleration)"},
      {"u_c_m_s2", "m/s^2", "number", "controller's suggested input"},
      {"u_applied_m_s2", "m/s^2", "number", "input that drove the cart"},
      {"accepted", "1", "boolean", "1 when the applied criterion accepted u_user"},
      {"criterion_value", "1", "number", "applied criterion's value; empty when none applied"},
      {"shadow_accepted", "1", "boolean", "shadow criterion's decision; empty when none ran"},
      {"shadow_value", "1", "number", "shadow criterion's value; empty when none ran"},
      {"handle_force_n", "N", "number", "force on the handle along the task axis"},
  };
  return columns;
}

const std::vector<ColumnSpec>& DeviceSampleColumns() {
  static const std::vector<ColumnSpec> columns = {
      {"t_s", "s", "number", "time since trial start"},
      {"position_m", "m", "number", "handle position along the task axis"},
      {"velocity_m_s", "m/s", "number", "handle velocity"},
      {"acceleration_m_s2", "m/s^2", "number", "handle acceleration"},
      {"force_n", "N", "number", "measured handle force"},
      {"u_user_m_s2", "m/s^2", "number", "participant's input as the device derived it"},
      {"flags", "", "integer",
       "bits 24-31: device mode (0 disabled, 1 enabled, 2 safe hold); bits 0-23: fault bits "
       "active at the tick: 0x1 watchdog (latched), 0x2 e-stop (latched), 0x4 workspace limit, "
       "0x8 velocity limit, 0x10 force clamped, 0x20 invalid force sample ignored, 0x40 loop "
       "overrun, 0x80 lockstep wall-clock lease (latched), 0x100 device stopping (latched)"},
  };
  return columns;
}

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
      const SessionSetup& setup = s.setup;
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
          .Text(s.software_version)
          .Number(setup.arm_mass_kg)
          .Number(setup.shoulder_x_m)
          .Number(setup.shoulder_y_m)
          .Number(setup.shoulder_z_m)
          .Number(setup.limit_left_m)
          .Number(setup.limit_right_m)
          .Number(setup.k_cart)
          .Text(setup.extra_json);
      sessions_csv.EndRow();
      ++summary.sessions;

      const std::string session_dir = "sub-" + p.code + "/ses-" + std::to_string(s.session_number);
      fs::create_directories(directory / session_dir, error);
      if (error) {
        throw StorageError("cannot create export directory " + (directory / session_dir).string() +
                           ": " + error.message());
      }
      for (const TrialRecord& t : database.ListTrialsOfSession(s.id)) {
        std::string stem =
            session_dir + "/sub-" + p.code + "_ses-" + std::to_string(s.session_number);
        if (run > 1) stem += "_run-" + std::to_string(run);
        stem += "_set-" + std::to_string(t.set_number) + "_trial-" +
                std::to_string(t.trial_number) + "_att-" + std::to_string(t.attempt);
        const std::string samples_file = stem + "_samples.csv";
        const std::vector<SampleRecord> samples = database.LoadSamples(t.id);
        {
          CsvWriter csv(directory / samples_file, Names(SampleColumns()));
          for (const SampleRecord& x : samples) {
            csv.Number(x.t_s)
                .Number(x.theta_rad)
                .Number(x.theta_dot_rad_s)
                .Number(x.x_c_m)
                .Number(x.x_c_dot_m_s)
                .Number(x.u_user_m_s2)
                .Number(x.u_c_m_s2)
                .Number(x.u_applied_m_s2)
                .Integer(std::int64_t{x.accepted ? 1 : 0})
                .Number(x.criterion_value)
                .Integer(OptionalBool(x.shadow_accepted))
                .Number(x.shadow_value)
                .Number(x.handle_force_n);
            csv.EndRow();
          }
          close(csv);
        }
        summary.samples += static_cast<std::int64_t>(samples.size());
        std::string device_file;
        if (options.device_samples) {
          device_file = stem + "_device.csv";
          const std::vector<DeviceSample> device = database.LoadDeviceSamples(t.id);
          CsvWriter csv(directory / device_file, Names(DeviceSampleColumns()));
          for (const DeviceSample& d : device) {
            csv.Number(d.t_s)
                .Number(static_cast<double>(d.position_m))
                .Number(static_cast<double>(d.velocity_m_s))
                .Number(static_cast<double>(d.acceleration_m_s2))
                .Number(static_cast<double>(d.force_n))
                .Number(static_cast<double>(d.u_user_m_s2))
                .Integer(std::int64_t{d.flags});
            csv.EndRow();
          }
          close(csv);
          summary.device_samples += static_cast<std::int64_t>(device.size());
        }
        const TrialMetrics& m = t.metrics;
        const TimingQc& q = t.timing;
        trials_csv.Integer(t.id)
            .Text(p.code)
            .Text(p.group_code)
            .Integer(s.session_number)
            .Integer(s.id)
            .Integer(t.set_number)
            .Integer(t.trial_number)
            .Integer(t.attempt)
            .Text(t.assistance)
            .Text(t.shadow_criterion)
            .Text(ToString(t.status))
            .Text(t.status_reason)
            .Text(base::FormatUtc(t.started_at))
            .Text(OptionalTime(t.ended_at))
            .Number(m.success)
            .Number(m.time_to_success_s)
            .Number(m.balance_time_s)
            .Number(m.rms_error)
            .Number(m.ergodic_metric)
            .Number(m.pra)
            .Number(m.shadow_pra)
            .Number(m.actions)
            .Number(m.rejected_actions)
            .Number(q.ticks)
            .Number(q.tick_period_mean_s)
            .Number(q.tick_jitter_p99_s)
            .Number(q.tick_jitter_max_s)
            .Number(q.overruns)
            .Number(q.device_round_trip_p99_s)
            .Integer(t.samples_dropped)
            .Integer(t.device_samples_dropped)
            .Integer(static_cast<std::int64_t>(samples.size()))
            .Text(samples_file)
            .Text(device_file)
            .Text(t.parameters_json);
        trials_csv.EndRow();
        ++summary.trials;
      }
    }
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
