#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

#include "hsc/core/records/device_sample.hpp"
#include "hsc/storage/records.hpp"

/// Each stored record described once (ARCHITECTURE §5): one table of field descriptors per record,
/// from which the SQL (CREATE, INSERT, UPDATE, SELECT, binding, reading), the recovery file's
/// sample layouts, the CSV export and the data dictionary are derived. Add a field here (with the
/// schema version that adds its column) and every path carries it.
namespace hsc::storage {

/// A field of a part of a record: `(record.*part).*member`, e.g. TrialRecord::timing.ticks.
template <typename Record, typename Part>
struct PartMember {
  Part Record::*part;
  std::optional<double> Part::*member;
};

/// A stored value of type T that is not a member of `Record` as it is (a double member kept as
/// float32, one element of an array, two members packed into one integer): how it is read from
/// a record and written into one. Written once, beside the table that uses it.
template <typename Record, typename T>
struct FieldAccessor {
  T (*get)(const Record&);
  void (*set)(Record&, T);
};

/// A member of a part that is stored as a number or NULL: a flag as 1 or 0, a count, a value;
/// an empty optional as NULL.
template <typename Part>
using NumberMember = std::variant<bool Part::*, int Part::*, double Part::*,
                                  std::optional<int> Part::*, std::optional<double> Part::*>;

/// A field of an optional part of a record: `(record.*part)->*member`, e.g.
/// TrialRecord::metrics->success. Its column is a number, NULL when the part is empty (e.g. metrics
/// not computed) or the member is; a part is present when any of its columns is not NULL, and
/// then each of its members that is not optional must have one.
template <typename Record, typename Part>
struct OptionalPartMember {
  using PartType = Part;
  std::optional<Part> Record::*part;
  NumberMember<Part> member;
};

/// Where a field of `Record` is: a pointer to member of one of the value types stored, a member of
/// an optional part, or the accessor of a value that is not a member as it is.
template <typename Record>
using FieldMember =
    std::variant<double Record::*, float Record::*, bool Record::*, int Record::*,
                 std::int64_t Record::*, std::uint32_t Record::*, std::string Record::*,
                 UtcTime Record::*, std::optional<UtcTime> Record::*, core::TrialStatus Record::*,
                 std::optional<double> Record::*, std::optional<bool> Record::*,
                 std::optional<int> Record::*, OptionalPartMember<Record, core::TrialMetrics>,
                 PartMember<Record, TimingQc>, FieldAccessor<Record, float>,
                 FieldAccessor<Record, std::uint32_t>>;

/// When the database writes a field's column: none (the database assigns it, e.g. the row id), at
/// the row's insert, at a trial's end (TrialStore::Finish), or both.
enum FieldWrite : unsigned {
  kWrittenByDatabase = 0,
  kWrittenAtStart = 1U << 0,
  kWrittenAtEnd = 1U << 1,
};

/// One stored field: its column in the database, the CSV export and the data dictionary.
template <typename Record>
struct Field {
  std::string_view name;         ///< column name in the database and (unless renamed) the CSV
  std::string_view unit;         ///< SI unit, "1" for dimensionless, "" for text and identifiers
  std::string_view type;         ///< dictionary type: integer, number, text, datetime, boolean
  std::string_view description;  ///< the data dictionary's meaning
  FieldMember<Record> member;
  int since = 1;                         ///< schema version that added the column
  std::string_view sql_default = {};     ///< the column's DEFAULT, e.g. "''"; none when empty
  std::string_view sql_constraint = {};  ///< e.g. "REFERENCES sessions(session_id)"
  unsigned written = kWrittenAtStart;    ///< FieldWrite bits
  std::string_view export_name = {};     ///< CSV header when it is not `name`
  /// The schema version from which an optional member's column may be NULL, when the member
  /// became optional after its column was added (its column was NOT NULL before); 0 when it was
  /// optional from the start.
  int optional_since = 0;

  constexpr std::string_view csv_name() const { return export_name.empty() ? name : export_name; }
};

// --- the tables ----------------------------------------------------------------------------------

/// SampleRecord, one filter tick: table `samples` (after trial_id, seq), `*_samples.csv`, and the
/// recovery file's filter samples (f64 values in this order, then the flag bits in this order).
inline constexpr std::array<Field<SampleRecord>, 13> kSampleFields{{
    {"t_s", "s", "number", "time since trial start", &SampleRecord::t_s},
    {"theta_rad", "rad", "number", "pendulum angle, 0 upright, wrapped to (-pi, pi]",
     &SampleRecord::theta_rad},
    {"theta_dot_rad_s", "rad/s", "number", "pendulum angular velocity",
     &SampleRecord::theta_dot_rad_s},
    {"x_c_m", "m", "number", "cart position", &SampleRecord::x_c_m},
    {"x_c_dot_m_s", "m/s", "number", "cart velocity", &SampleRecord::x_c_dot_m_s},
    {"u_user_m_s2", "m/s^2", "number", "participant's input (cart acceleration)",
     &SampleRecord::u_user_m_s2},
    {"u_c_m_s2",
     "m/s^2",
     "number",
     "controller's suggested input; empty when no decision used the controller (unassisted, or "
     "MIG with the zero nominal): the offline re-evaluation gives it from the stored states",
     &SampleRecord::u_c_m_s2,
     1,
     {},
     {},
     kWrittenAtStart,
     {},
     4},
    {"u_applied_m_s2", "m/s^2", "number", "input that drove the cart",
     &SampleRecord::u_applied_m_s2},
    {"accepted", "1", "boolean", "1 when the applied criterion accepted u_user",
     &SampleRecord::accepted},
    {"criterion_value", "1", "number", "applied criterion's value; empty when none applied",
     &SampleRecord::criterion_value},
    {"shadow_accepted", "1", "boolean", "shadow criterion's decision; empty when none ran",
     &SampleRecord::shadow_accepted},
    {"shadow_value", "1", "number", "shadow criterion's value; empty when none ran",
     &SampleRecord::shadow_value},
    {"handle_force_n", "N", "number", "force on the handle along the task axis",
     &SampleRecord::handle_force_n},
}};

namespace detail {

// The device sample's stored values that are not its members as they are (storage/README.md,
// "Device samples"): a double member as float32, the force along the task axis (x), and the
// packed flags, bits 24-31 the device mode and bits 0-23 the fault bits.
template <double core::DeviceSample::*Member>
inline constexpr FieldAccessor<core::DeviceSample, float> kDeviceFloat32{
    [](const core::DeviceSample& d) { return static_cast<float>(d.*Member); },
    [](core::DeviceSample& d, float value) { d.*Member = static_cast<double>(value); }};

inline constexpr FieldAccessor<core::DeviceSample, float> kDeviceForceX{
    [](const core::DeviceSample& d) { return static_cast<float>(d.force_n[0]); },
    [](core::DeviceSample& d, float value) { d.force_n[0] = static_cast<double>(value); }};

inline constexpr std::uint32_t kDeviceFaultBits = 0x00FFFFFFU;
static_assert(core::kFaultShutdown <= kDeviceFaultBits, "every fault bit fits below the mode");

inline constexpr FieldAccessor<core::DeviceSample, std::uint32_t> kDeviceFlags{
    [](const core::DeviceSample& d) {
      return (static_cast<std::uint32_t>(d.mode) << 24) | (d.faults & kDeviceFaultBits);
    },
    [](core::DeviceSample& d, std::uint32_t flags) {
      d.mode = static_cast<core::DeviceMode>(flags >> 24);
      d.faults = flags & kDeviceFaultBits;
    }};

}  // namespace detail

/// core::DeviceSample, one 1 kHz tick: the BLOB columns of `device_samples` (the double, the
/// time, as a float32 offset from the chunk's t0_s), `*_device.csv`, and the recovery file's
/// device samples (f64, f32 and u32 values in this order). The time is `time_s` as the writer
/// was given it, which the app counts from the trial's first device tick. A loaded sample
/// carries time_s, p_m, v_mps, a_mps2, force_n[0] and u_user_mps2 (the last five at float32
/// precision), mode and faults (bits 0-23); its other members keep their defaults.
inline constexpr std::array<Field<core::DeviceSample>, 7> kDeviceSampleFields{{
    {"t_s", "s", "number", "time since trial start", &core::DeviceSample::time_s},
    {"position_m", "m", "number", "handle position along the task axis",
     detail::kDeviceFloat32<&core::DeviceSample::p_m>},
    {"velocity_m_s", "m/s", "number", "handle velocity",
     detail::kDeviceFloat32<&core::DeviceSample::v_mps>},
    {"acceleration_m_s2", "m/s^2", "number", "handle acceleration",
     detail::kDeviceFloat32<&core::DeviceSample::a_mps2>},
    {"force_n", "N", "number", "measured handle force", detail::kDeviceForceX},
    {"u_user_m_s2", "m/s^2", "number", "participant's input as the device derived it",
     detail::kDeviceFloat32<&core::DeviceSample::u_user_mps2>},
    {"flags", "", "integer",
     "bits 24-31: device mode (0 disabled, 1 enabled, 2 safe hold); bits 0-23: fault bits "
     "active at the tick: 0x1 watchdog (latched), 0x2 e-stop (latched), 0x4 workspace limit, "
     "0x8 velocity limit, 0x10 force clamped, 0x20 invalid force sample ignored, 0x40 loop "
     "overrun, 0x80 lockstep wall-clock lease (latched), 0x100 device stopping (latched)",
     detail::kDeviceFlags},
}};

/// core::TrialMetrics, a trial's metrics (stored as they are computed, ARCHITECTURE §5): columns
/// of `trials` (each a number, NULL while the metrics are not computed), `trials.csv`, the
/// recovery file's `outcome.metrics`. A flag is stored as 1 or 0 and a count as a number.
inline constexpr std::array<Field<core::TrialMetrics>, 10> kTrialMetricsFields{{
    {"success", "1", "boolean", "1 when the success region was reached at least once",
     &core::TrialMetrics::success},
    {"time_to_success_s", "s", "number",
     "first time in the success region; the trial duration if never",
     &core::TrialMetrics::time_to_success_s},
    {"balance_time_s", "s", "number", "total time in the success region",
     &core::TrialMetrics::balance_time_s},
    {"rms_error", "1", "number", "sqrt(mean theta^2) / pi (theta wrapped)",
     &core::TrialMetrics::rms_error},
    {"ergodic_metric", "1", "number",
     "ergodic metric of the (theta, theta_dot) trajectory against the upright goal",
     &core::TrialMetrics::ergodic_metric},
    {"pra", "1", "number",
     "rejected actions / actions of the applied criterion; empty when none ran",
     &core::TrialMetrics::pra},
    {"shadow_pra", "1", "number",
     "the same for the shadow criterion (never applied), over the samples it judged; empty when "
     "none ran",
     &core::TrialMetrics::shadow_pra},
    {"actions", "1", "number",
     "samples the applied criterion judged with |u_user| above the dead-band; 0 when none ran",
     &core::TrialMetrics::actions},
    {"rejected_actions", "1", "number",
     "actions the applied criterion rejected; empty when none ran",
     &core::TrialMetrics::rejected_actions},
    {"shadow_rejected_actions", "1", "number",
     "actions the shadow criterion would have rejected; empty when none ran, and for a trial "
     "stored before schema version 3 that ran it without an applied criterion (not recorded)",
     &core::TrialMetrics::shadow_rejected_actions, 3},
}};

/// TimingQc, a trial's timing quality: columns of `trials`, `trials.csv`, the recovery file's
/// `outcome.timing`.
inline constexpr std::array<Field<TimingQc>, 6> kTimingQcFields{{
    {"ticks", "1", "number", "filter ticks run", &TimingQc::ticks},
    {"tick_period_mean_s", "s", "number", "mean filter tick period", &TimingQc::tick_period_mean_s},
    {"tick_jitter_p99_s", "s", "number", "99th percentile of |period - t_s|",
     &TimingQc::tick_jitter_p99_s},
    {"tick_jitter_max_s", "s", "number", "largest |period - t_s|", &TimingQc::tick_jitter_max_s},
    {"overruns", "1", "number", "ticks that missed their deadline", &TimingQc::overruns},
    {"device_round_trip_p99_s", "s", "number", "99th percentile app-device round trip",
     &TimingQc::device_round_trip_p99_s},
}};

namespace detail {

// The fields of a part as fields of the record that holds it (a field's name, description,
// version and SQL stay the part's; when the database writes them is the record's).
template <typename Record, typename Part, std::size_t N>
constexpr std::array<Field<Record>, N> OfPart(Part Record::*part,
                                              const std::array<Field<Part>, N>& fields,
                                              unsigned written) {
  std::array<Field<Record>, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    const Field<Part>& f = fields[i];
    out[i] = Field<Record>{
        f.name,
        f.unit,
        f.type,
        f.description,
        PartMember<Record, Part>{part, std::get<std::optional<double> Part::*>(f.member)},
        f.since,
        f.sql_default,
        f.sql_constraint,
        written,
        f.export_name};
  }
  return out;
}

// A member of a part's table as a member stored as a number; any other is a mistake in the table
// (a compile-time error where the table is built).
template <typename Part>
constexpr NumberMember<Part> AsNumberMember(const FieldMember<Part>& member) {
  return std::visit(
      [](auto m) -> NumberMember<Part> {
        if constexpr (std::is_constructible_v<NumberMember<Part>, decltype(m)>) {
          return NumberMember<Part>(m);
        } else {
          throw std::logic_error("a member of an optional part that is not stored as a number");
        }
      },
      member);
}

template <typename Record, typename Part, std::size_t N>
constexpr std::array<Field<Record>, N> OfOptionalPart(std::optional<Part> Record::*part,
                                                      const std::array<Field<Part>, N>& fields,
                                                      unsigned written) {
  std::array<Field<Record>, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    const Field<Part>& f = fields[i];
    out[i] = Field<Record>{f.name,
                           f.unit,
                           f.type,
                           f.description,
                           OptionalPartMember<Record, Part>{part, AsNumberMember(f.member)},
                           f.since,
                           f.sql_default,
                           f.sql_constraint,
                           written,
                           f.export_name};
  }
  return out;
}

template <typename T, std::size_t... N>
constexpr std::array<T, (N + ...)> Concat(const std::array<T, N>&... parts) {
  std::array<T, (N + ...)> out{};
  std::size_t at = 0;
  ((std::copy(parts.begin(), parts.end(), out.begin() + static_cast<std::ptrdiff_t>(at)), at += N),
   ...);
  return out;
}

inline constexpr std::array<Field<TrialRecord>, 1> kTrialId{{
    {"trial_id",
     "",
     "integer",
     "database id of the trial",
     &TrialRecord::id,
     1,
     {},
     "PRIMARY KEY",
     kWrittenByDatabase},
}};

}  // namespace detail

/// Which trial a TrialRecord is: its session, set, trial and attempt (the UNIQUE key of table
/// `trials`, and the recovery file's `trial`).
inline constexpr std::array<Field<TrialRecord>, 4> kTrialKeyFields{{
    {"session_id",
     "",
     "integer",
     "database id of the session (sessions.csv)",
     &TrialRecord::session_id,
     1,
     {},
     "REFERENCES sessions(session_id)"},
    {"set_number",
     "",
     "integer",
     "set number within the session (1-based)",
     &TrialRecord::set_number,
     1,
     {},
     {},
     kWrittenAtStart,
     "set"},
    {"trial_number",
     "",
     "integer",
     "trial number within the set (1-based)",
     &TrialRecord::trial_number,
     1,
     {},
     {},
     kWrittenAtStart,
     "trial"},
    {"attempt", "", "integer",
     "1 for the first try of this trial, 2 after an abort and repeat, ...", &TrialRecord::attempt},
}};

namespace detail {

inline constexpr std::array<Field<TrialRecord>, 7> kTrialRow{{
    {"assistance", "", "text", "assistance mode applied: none, mig, ocip, ...",
     &TrialRecord::assistance},
    {"shadow_criterion", "", "text", "criterion evaluated but never applied; empty when none",
     &TrialRecord::shadow_criterion, 1, "''"},
    {"parameters_json", "", "text",
     "every task, controller and metric parameter of the trial, as JSON",
     &TrialRecord::parameters_json},
    {"started_at", "", "datetime", "trial start, ISO 8601 UTC", &TrialRecord::started_at},
    {"ended_at",
     "",
     "datetime",
     "trial end, ISO 8601 UTC; empty when it never ended",
     &TrialRecord::ended_at,
     1,
     {},
     {},
     kWrittenAtEnd},
    {"status",
     "",
     "text",
     "running, complete, aborted or incomplete",
     &TrialRecord::status,
     1,
     {},
     {},
     kWrittenAtStart | kWrittenAtEnd},
    {"status_reason",
     "",
     "text",
     "why an aborted or incomplete trial ended",
     &TrialRecord::status_reason,
     1,
     "''",
     {},
     kWrittenAtEnd},
}};

/// The trial's metrics and timing QC as fields of the trial, written at its end.
inline constexpr auto kTrialMetrics =
    OfOptionalPart(&TrialRecord::metrics, kTrialMetricsFields, kWrittenAtEnd);
inline constexpr auto kTrialTiming = OfPart(&TrialRecord::timing, kTimingQcFields, kWrittenAtEnd);

/// The dropped-sample counts, written at the trial's end.
inline constexpr std::array<Field<TrialRecord>, 2> kTrialDropped{{
    {"samples_dropped",
     "1",
     "integer",
     "filter samples lost to a full hand-off queue (should be 0)",
     &TrialRecord::samples_dropped,
     2,
     "0",
     {},
     kWrittenAtEnd},
    {"device_samples_dropped",
     "1",
     "integer",
     "device samples lost to a full hand-off queue (should be 0)",
     &TrialRecord::device_samples_dropped,
     2,
     "0",
     {},
     kWrittenAtEnd},
}};

}  // namespace detail

/// TrialRecord with its core::TrialMetrics and TimingQc: the columns of table `trials`, and of
/// `trials.csv`, in this order within each schema version (a later version's columns are appended
/// to the table the earlier ones made, and go last in the export). The row is inserted with the
/// kWrittenAtStart fields and ended with the kWrittenAtEnd ones.
inline constexpr auto kTrialFields =
    detail::Concat(detail::kTrialId, kTrialKeyFields, detail::kTrialRow, detail::kTrialMetrics,
                   detail::kTrialTiming, detail::kTrialDropped);

/// SessionSetup, a session's set-up at the robot: the last columns of `sessions` and
/// `sessions.csv`.
inline constexpr std::array<Field<SessionSetup>, 8> kSessionSetupFields{{
    {"arm_mass_kg", "kg", "number", "arm mass used for the admittance model",
     &SessionSetup::arm_mass_kg},
    {"shoulder_x_m", "m", "number", "shoulder position in the robot frame, x",
     &SessionSetup::shoulder_x_m},
    {"shoulder_y_m", "m", "number", "shoulder position in the robot frame, y",
     &SessionSetup::shoulder_y_m},
    {"shoulder_z_m", "m", "number", "shoulder position in the robot frame, z",
     &SessionSetup::shoulder_z_m},
    {"limit_left_m", "m", "number", "handle workspace limit, left", &SessionSetup::limit_left_m},
    {"limit_right_m", "m", "number", "handle workspace limit, right", &SessionSetup::limit_right_m},
    {"k_cart", "1", "number", "cart metres per handle metre", &SessionSetup::k_cart},
    {"setup_json", "", "text", "further setup values, as JSON", &SessionSetup::extra_json, 1,
     "'{}'"},
}};

// --- access --------------------------------------------------------------------------------------

namespace detail {

template <typename Member>
struct IsPartMember : std::false_type {};
template <typename Record, typename Part>
struct IsPartMember<PartMember<Record, Part>> : std::true_type {};

template <typename Member>
struct IsOptionalPartMember : std::false_type {};
template <typename Record, typename Part>
struct IsOptionalPartMember<OptionalPartMember<Record, Part>> : std::true_type {};

template <typename Record, typename Member>
constexpr decltype(auto) At(Record& record, Member member) {
  if constexpr (IsPartMember<Member>::value) {
    return ((record.*member.part).*member.member);
  } else {
    return (record.*member);
  }
}

template <typename T, typename Variant>
struct IsAlternative;
template <typename T, typename... Alternatives>
struct IsAlternative<T, std::variant<Alternatives...>>
    : std::disjunction<std::is_same<T, Alternatives>...> {};

template <typename Member>
struct IsAccessor : std::false_type {};
template <typename Record, typename T>
struct IsAccessor<FieldAccessor<Record, T>> : std::true_type {};

// `fn` of an accessor's value: a copy of it, written back into a non-const record afterwards.
template <typename Record, typename T, typename Fn>
constexpr decltype(auto) Through(Record& record, FieldAccessor<std::remove_const_t<Record>, T> a,
                                 Fn& fn) {
  if constexpr (std::is_const_v<Record>) {
    return fn(a.get(record));
  } else {
    T value = a.get(record);
    if constexpr (std::is_void_v<decltype(fn(value))>) {
      fn(value);
      a.set(record, value);
    } else {
      auto result = fn(value);
      a.set(record, value);
      return result;
    }
  }
}

template <typename Member>
struct ValueOf;
template <typename Record, typename T>
struct ValueOf<T Record::*> {
  using type = T;
};
template <typename Record, typename Part>
struct ValueOf<PartMember<Record, Part>> {
  using type = std::optional<double>;
};
template <typename Record, typename T>
struct ValueOf<FieldAccessor<Record, T>> {
  using type = T;
};
template <typename Record, typename Part>
struct ValueOf<OptionalPartMember<Record, Part>> {
  using type = std::optional<double>;
};

}  // namespace detail

/// The number a part's member is stored as: a flag 1 or 0, a count or a value itself; empty when
/// the member is an empty optional.
template <typename Part>
constexpr std::optional<double> StoredNumber(const Part& part, const NumberMember<Part>& member) {
  return std::visit(
      [&](auto m) -> std::optional<double> {
        const auto& v = part.*m;
        using T = std::remove_cvref_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) {
          return v ? 1.0 : 0.0;
        } else if constexpr (std::is_same_v<T, std::optional<int>>) {
          return v ? std::optional<double>(*v) : std::nullopt;
        } else {
          return v;
        }
      },
      member);
}

/// Whether a part can be without the member (an optional one), so that its stored NULL is no
/// error.
template <typename Part>
constexpr bool IsOptionalMember(const NumberMember<Part>& member) {
  return std::holds_alternative<std::optional<int> Part::*>(member) ||
         std::holds_alternative<std::optional<double> Part::*>(member);
}

/// Sets a part's member from the number it is stored as (field `name`, for the message).
/// @throws std::invalid_argument for a flag that is not 0 or 1, a count that is not a whole
/// number of int's range, or a value that is not finite where a flag or count is expected.
template <typename Part>
void SetStoredNumber(Part& part, const NumberMember<Part>& member, double number,
                     std::string_view name) {
  auto fail = [&](const char* expected) {
    std::array<char, 32> text{};
    const auto end = std::to_chars(text.data(), text.data() + text.size(), number).ptr;
    throw std::invalid_argument("field " + std::string(name) + " = " +
                                std::string(text.data(), end) + "; expected " + expected);
  };
  std::visit(
      [&](auto m) {
        auto& v = part.*m;
        using T = std::remove_cvref_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) {
          if (number != 0.0 && number != 1.0) fail("0 or 1");
          v = number == 1.0;
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::optional<int>>) {
          // Within int's range and whole (NaN fails both comparisons).
          if (!(number >= -2147483648.0 && number <= 2147483647.0) ||
              number != static_cast<double>(static_cast<int>(number))) {
            fail("a whole number (a count)");
          }
          v = static_cast<int>(number);
        } else {
          v = number;
        }
      },
      member);
}

/// What a visit of a field of an optional part gets for a record it may change: the record's
/// slot for the stored number. Reading a record, set each field whose stored value is not NULL;
/// then a part that is present must have had a number for each member it cannot be without.
template <typename Record, typename Part>
class OptionalPartSlot {
 public:
  OptionalPartSlot(Record& record, const OptionalPartMember<Record, Part>& member)
      : record_(record), member_(member) {}

  /// Sets the member, making the part (every other member at its default) when it is empty.
  /// @throws std::invalid_argument as SetStoredNumber.
  void Set(double number, std::string_view name) const {
    std::optional<Part>& part = record_.*member_.part;
    if (!part) part.emplace();
    SetStoredNumber(*part, member_.member, number, name);
  }
  /// Empties the part (before a record's fields are set from stored values).
  void ClearPart() const { (record_.*member_.part).reset(); }
  /// True when the part is present and cannot be without this member: a NULL stored for it is
  /// then a record that is not whole.
  bool NeedsNumber() const {
    return (record_.*member_.part).has_value() && !IsOptionalMember(member_.member);
  }

 private:
  Record& record_;
  OptionalPartMember<Record, Part> member_;
};

template <typename T>
struct IsOptionalPartSlot : std::false_type {};
template <typename Record, typename Part>
struct IsOptionalPartSlot<OptionalPartSlot<Record, Part>> : std::true_type {};

/// Calls `fn` with `std::type_identity<T>{}`, T the field's value type, and returns what it
/// returns.
template <typename Record, typename Fn>
constexpr decltype(auto) VisitFieldType(const Field<Record>& field, Fn&& fn) {
  return std::visit(
      [&](auto member) -> decltype(auto) {
        return fn(std::type_identity<typename detail::ValueOf<decltype(member)>::type>{});
      },
      field.member);
}

/// Calls `fn` with a reference to the field's value in `record` (a const one for a const record)
/// and returns what it returns (the same type for every value type). A field behind an accessor
/// gives `fn` a copy of its value, which for a non-const record is set back when `fn` returns. A
/// field of an optional part is, for a const record, its stored number (std::optional<double>,
/// empty when the part or the member is), and otherwise its OptionalPartSlot.
template <typename Record, typename Fn>
constexpr decltype(auto) VisitField(const Field<std::remove_const_t<Record>>& field, Record& record,
                                    Fn&& fn) {
  return std::visit(
      [&](auto member) -> decltype(auto) {
        using Member = decltype(member);
        if constexpr (detail::IsAccessor<Member>::value) {
          return detail::Through(record, member, fn);
        } else if constexpr (detail::IsOptionalPartMember<Member>::value) {
          using Part = typename Member::PartType;
          if constexpr (std::is_const_v<Record>) {
            const std::optional<Part>& part = record.*member.part;
            const std::optional<double> number =
                part ? StoredNumber(*part, member.member) : std::nullopt;
            return fn(number);
          } else {
            OptionalPartSlot<Record, Part> slot(record, member);
            return fn(slot);
          }
        } else {
          return fn(detail::At(record, member));
        }
      },
      field.member);
}

/// Empties the optional parts of `record` whose fields are among `fields`.
template <typename Record>
void ClearOptionalParts(std::span<const Field<Record>> fields, Record& record) {
  for (const Field<Record>& f : fields) {
    VisitField(f, record, [](auto& v) {
      if constexpr (IsOptionalPartSlot<std::remove_cvref_t<decltype(v)>>::value) v.ClearPart();
    });
  }
}

/// After the fields of `record` were set from stored values (NULL ones left alone): throws when
/// a part that is present had a NULL for a member it cannot be without. `is_null(i)` says
/// whether fields[i] was stored as NULL.
/// @throws std::invalid_argument naming the field.
template <typename Record, typename IsNull>
void CheckOptionalParts(std::span<const Field<Record>> fields, Record& record, IsNull&& is_null) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    VisitField(fields[i], record, [&](auto& v) {
      if constexpr (IsOptionalPartSlot<std::remove_cvref_t<decltype(v)>>::value) {
        if (v.NeedsNumber() && is_null(i)) {
          throw std::invalid_argument("field " + std::string(fields[i].name) +
                                      " is empty where the other fields of its part are stored; "
                                      "expected a number");
        }
      }
    });
  }
}

/// True when the field's value is of type T.
template <typename T, typename Record>
constexpr bool Holds(const Field<Record>& field) {
  if constexpr (std::is_same_v<T, std::optional<double>>) {
    if (std::holds_alternative<OptionalPartMember<Record, core::TrialMetrics>>(field.member) ||
        std::holds_alternative<PartMember<Record, TimingQc>>(field.member)) {
      return true;
    }
  }
  if constexpr (detail::IsAlternative<FieldAccessor<Record, T>, FieldMember<Record>>::value) {
    if (std::holds_alternative<FieldAccessor<Record, T>>(field.member)) return true;
  }
  return std::holds_alternative<T Record::*>(field.member);
}

/// The field called `name`, or nullptr.
template <typename Record, std::size_t N>
constexpr const Field<Record>* FindField(const std::array<Field<Record>, N>& fields,
                                         std::string_view name) {
  for (const Field<Record>& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

/// Whether a field is called `name`. Unlike comparing FindField's pointer, usable in constant
/// expressions under the sanitizers too (GCC does not fold a global's address there).
template <typename Record, std::size_t N>
constexpr bool HasField(const std::array<Field<Record>, N>& fields, std::string_view name) {
  for (const Field<Record>& f : fields) {
    if (f.name == name) return true;
  }
  return false;
}

}  // namespace hsc::storage
