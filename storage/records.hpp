#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "hsc/base/utc_time.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/core/records/trial_status.hpp"

/// Plain records of the clinic's database. A trial's status and metrics are core's records
/// (core::TrialStatus, core::TrialMetrics), stored as they are; the app maps the other core and
/// protocol types into these. Units are in the field names; times are UTC wall-clock instants
/// stored as ISO 8601 text.
namespace hsc::storage {

/// A UTC wall-clock instant with millisecond resolution (what the database stores).
using UtcTime = base::UtcTime;

/// Who did something and why, for the audit log.
struct Actor {
  std::string who;  ///< operator or program name, e.g. "operator:jd" or "hsc session run"
  std::string why;  ///< free text; may be empty
};

/// A study created from a protocol file.
struct StudyRecord {
  std::int64_t id = 0;  ///< assigned by the database
  std::string code;     ///< short unique code, e.g. "mig-2026"
  std::string title;
  std::string protocol_json;    ///< the whole protocol file, verbatim
  std::string protocol_sha256;  ///< hex digest of protocol_json, computed by the database
  std::string
      allocation_sha256;  ///< hex digest of the imported allocation table; empty until imported
  UtcTime created_at{};
};

/// One row of the statistician's allocation table, as imported. The seed that generated the
/// table never reaches the database.
struct AllocationRow {
  std::string stratum;        ///< e.g. "sex=F"
  std::int64_t sequence = 0;  ///< position within the stratum, 1-based
  std::string group_code;     ///< e.g. "training"
};

/// The one allocation row revealed at an enrolment.
struct AllocationReveal {
  std::string stratum;
  std::int64_t sequence = 0;
  std::string group_code;
  UtcTime revealed_at{};
};

/// A pseudonymous participant (no names, ever).
struct ParticipantRecord {
  std::int64_t id = 0;  ///< assigned by the database
  std::int64_t study_id = 0;
  std::string code;        ///< pseudonym, e.g. "P007"; letters, digits, '-' and '_' only
  std::string sex;         ///< e.g. "F", "M", "X"
  std::string age_band;    ///< e.g. "18-29"
  std::string handedness;  ///< e.g. "right"
  std::string stratum;     ///< stratum the allocation was drawn from
  std::string group_code;  ///< revealed group; empty before enrolment completes
  std::string consent_version;
  UtcTime consent_at{};
  std::optional<UtcTime> withdrawn_at;
  std::string withdrawal_reason;
  std::optional<double> synthetic_skill;  ///< [0, 1] for simulated participants; empty for people
  UtcTime enrolled_at{};
};

/// The per-participant setup of a session at the robot.
struct SessionSetup {
  std::optional<double> arm_mass_kg;
  std::optional<double> shoulder_x_m;  ///< shoulder position in the robot frame
  std::optional<double> shoulder_y_m;
  std::optional<double> shoulder_z_m;
  std::optional<double> limit_left_m;  ///< handle workspace limits along the task axis
  std::optional<double> limit_right_m;
  std::optional<double> k_cart;   ///< cart metres per handle metre
  std::string extra_json = "{}";  ///< any further setup values, as a JSON object
};

enum class SessionStatus { kRunning, kComplete, kAborted, kIncomplete };

/// One scheduled session of a participant.
struct SessionRecord {
  std::int64_t id = 0;  ///< assigned by the database
  std::int64_t participant_id = 0;
  int session_number = 0;  ///< 1-based, as in the protocol's schedule
  std::optional<UtcTime> window_start;
  std::optional<UtcTime> window_end;
  UtcTime started_at{};
  std::optional<UtcTime> ended_at;
  SessionStatus status = SessionStatus::kRunning;
  std::string status_reason;
  std::string operator_name;
  std::string station;
  std::string software_version;
  SessionSetup setup;
};

/// Timing quality of one trial, as measured by the session runner.
struct TimingQc {
  std::optional<double> ticks;  ///< filter ticks run
  std::optional<double> tick_period_mean_s;
  std::optional<double> tick_jitter_p99_s;  ///< |period − t_s|, 99th percentile
  std::optional<double> tick_jitter_max_s;
  std::optional<double> overruns;  ///< ticks that missed their deadline
  std::optional<double> device_round_trip_p99_s;
};

/// One trial. Written at its start with status `running`; status, metrics and timing QC at its
/// end.
struct TrialRecord {
  std::int64_t id = 0;  ///< assigned by the database
  std::int64_t session_id = 0;
  int set_number = 0;                  ///< 1-based
  int trial_number = 0;                ///< 1-based within the set
  int attempt = 1;                     ///< 1 for the first try, 2 after an abort and repeat, ...
  std::string assistance;              ///< e.g. "none", "mig", "ocip"
  std::string shadow_criterion;        ///< e.g. "mig"; empty when none was evaluated
  std::string parameters_json = "{}";  ///< every task, controller and metric parameter
  UtcTime started_at{};
  std::optional<UtcTime> ended_at;
  core::TrialStatus status = core::TrialStatus::kRunning;
  std::string status_reason;
  std::optional<core::TrialMetrics> metrics;  ///< empty until computed at the trial's end
  TimingQc timing;
  std::int64_t samples_dropped = 0;         ///< filter samples lost to a full hand-off queue
  std::int64_t device_samples_dropped = 0;  ///< device samples lost to a full hand-off queue
};

/// How a trial ended.
struct TrialOutcome {
  core::TrialStatus status = core::TrialStatus::kComplete;  ///< complete, aborted or incomplete
  std::string reason;                                       ///< required for aborted and incomplete
  UtcTime ended_at{};
  std::optional<core::TrialMetrics> metrics;  ///< empty when they were not computed
  TimingQc timing;
  Actor actor;  ///< who ended it (an abort is audited)
};

/// One filter tick of a trial (t_s apart): the task state, the three inputs, the decision of the
/// applied criterion and of the shadow criterion, and the handle force, so a trial can be replayed.
struct SampleRecord {
  double t_s = 0.0;  ///< since trial start
  double theta_rad = 0.0;
  double theta_dot_rad_s = 0.0;
  double x_c_m = 0.0;
  double x_c_dot_m_s = 0.0;
  double u_user_m_s2 = 0.0;
  std::optional<double> u_c_m_s2;  ///< the controller's suggestion; empty when it did not run
  double u_applied_m_s2 = 0.0;     ///< what drove the cart
  bool accepted = true;
  std::optional<double> criterion_value;  ///< empty when no criterion was applied
  std::optional<bool> shadow_accepted;    ///< empty when no shadow criterion ran
  std::optional<double> shadow_value;
  double handle_force_n = 0.0;
};

// The 1 kHz device sample is core's record, core::DeviceSample (core/records/device_sample.hpp),
// stored as it is: record_fields.hpp, kDeviceSampleFields, says which of its members are kept.

/// How a chunk of device samples is stored as a BLOB.
enum class DeviceEncoding {
  kRawFloat32,   ///< column-major little-endian float32 arrays
  kZlibFloat32,  ///< the same, zlib-compressed
};

/// An entry of the append-only audit log.
struct AuditEvent {
  std::int64_t id = 0;  ///< assigned by the database
  UtcTime at{};         ///< when (UTC); the database fills it in when left at the epoch
  std::string who;
  std::string what;  ///< kind, e.g. "enrolment", "allocation reveal", "trial abort", "note"
  std::string why;
  std::optional<std::int64_t> study_id;
  std::optional<std::int64_t> participant_id;
  std::optional<std::int64_t> session_id;
  std::optional<std::int64_t> trial_id;
  std::string details_json = "{}";
};

/// "running", "complete", "aborted", "incomplete" (a trial's status has core::ToString).
const char* ToString(SessionStatus status);
/// @throws std::invalid_argument naming the text and the accepted values.
SessionStatus ParseSessionStatus(const std::string& text);

}  // namespace hsc::storage
