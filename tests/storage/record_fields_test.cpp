#include "hsc/storage/record_fields.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hsc/storage/database.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;
using hsc::test::TempDir;

// The dictionary types a value type may be described as.
template <typename T>
std::set<std::string> TypesFor() {
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float>) return {"number"};
  if constexpr (std::is_same_v<T, std::optional<double>>) return {"number", "boolean"};
  if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::optional<bool>>) {
    return {"boolean"};
  }
  if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t> ||
                std::is_same_v<T, std::uint32_t>) {
    return {"integer"};
  }
  if constexpr (std::is_same_v<T, std::string> || std::is_same_v<T, core::TrialStatus>) {
    return {"text"};
  }
  if constexpr (std::is_same_v<T, UtcTime> || std::is_same_v<T, std::optional<UtcTime>>) {
    return {"datetime"};
  }
  return {};
}

// The dictionary types of core::TrialMetrics' members: the flag is boolean, every value and
// count a number (their columns are REAL, as they always were).
template <typename T>
std::set<std::string> MetricTypesFor() {
  if constexpr (std::is_same_v<T, bool>) return {"boolean"};
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>> ||
                std::is_same_v<T, int> || std::is_same_v<T, std::optional<int>>) {
    return {"number"};
  }
  return {};
}

template <typename Record, std::size_t N>
void ExpectWellDescribed(const std::array<Field<Record>, N>& fields, bool metrics = false) {
  std::set<std::string_view> names;
  for (const Field<Record>& f : fields) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_FALSE(f.description.empty()) << f.name;
    EXPECT_GE(f.since, 1) << f.name;
    VisitFieldType(f, [&](auto type) {
      using T = typename decltype(type)::type;
      const std::set<std::string> types = metrics ? MetricTypesFor<T>() : TypesFor<T>();
      EXPECT_EQ(types.count(std::string(f.type)), 1u) << f.name << " is " << f.type;
      if (f.type == "number") {
        EXPECT_FALSE(f.unit.empty()) << f.name;
      }
    });
  }
}

TEST(RecordFields, EveryTableNamesEachFieldOnceWithATypeItsValueHas) {
  ExpectWellDescribed(kSampleFields);
  ExpectWellDescribed(kDeviceSampleFields);
  ExpectWellDescribed(kTrialMetricsFields, true);
  ExpectWellDescribed(kTimingQcFields);
  ExpectWellDescribed(kTrialFields);
  ExpectWellDescribed(kSessionSetupFields);
}

// The stored values of the core record (ARCHITECTURE §5): what each of the device sample's
// fields reads from it, and what writing a value sets.
TEST(RecordFields, DeviceSampleFieldsReadTheCoreRecordAsStoredAndSetOnlyTheirMembers) {
  core::DeviceSample d;
  d.time_s = 1.0 + 1e-9;  // t_s is the double as it is
  d.p_m = 0.1;            // the others narrowed to float32
  d.v_mps = -0.2;
  d.a_mps2 = 0.3;
  d.force_n = {4.1, 99.0, 99.0};  // along the task axis only
  d.u_user_mps2 = -0.7;
  d.mode = core::DeviceMode::kEnabled;
  d.faults = core::kFaultEStop | core::kFaultOverrun | 0x80000000U;  // bits 24-31 are the mode's
  std::vector<double> read;
  for (const auto& f : kDeviceSampleFields) {
    VisitField(f, static_cast<const core::DeviceSample&>(d), [&](const auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float> ||
                    std::is_same_v<T, std::uint32_t>) {
        read.push_back(static_cast<double>(v));
      }
    });
  }
  const std::vector<double> expected = {1.0 + 1e-9,
                                        static_cast<double>(0.1F),
                                        static_cast<double>(-0.2F),
                                        static_cast<double>(0.3F),
                                        static_cast<double>(4.1F),
                                        static_cast<double>(-0.7F),
                                        static_cast<double>(0x01000042U)};
  EXPECT_EQ(read, expected);

  core::DeviceSample set;
  for (const auto& f : kDeviceSampleFields) {
    VisitField(f, set, [&](auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float>) {
        v = static_cast<T>(f.name == "t_s" ? 2.5 : -1.5);
      } else if constexpr (std::is_same_v<T, std::uint32_t>) {
        v = 0x02000180U;
      }
    });
  }
  EXPECT_EQ(set.time_s, 2.5);
  EXPECT_EQ(set.p_m, -1.5);
  EXPECT_EQ(set.v_mps, -1.5);
  EXPECT_EQ(set.a_mps2, -1.5);
  EXPECT_EQ(set.force_n, (std::array<double, 3>{-1.5, 0.0, 0.0}));
  EXPECT_EQ(set.u_user_mps2, -1.5);
  EXPECT_EQ(set.mode, core::DeviceMode::kSafeHold);
  EXPECT_EQ(set.faults, core::kFaultLockstepDeadline | core::kFaultShutdown);
  EXPECT_EQ(set.cart_acc_mps2, 0.0);
  EXPECT_EQ(set.measured_p_m, 0.0);
}

// The data dictionary's flags entry names every fault bit and mode of the core record by value;
// each fault bit lies below the mode's bits.
TEST(RecordFields, DeviceFlagsDescriptionNamesEveryModeAndFaultBit) {
  const std::string text(FindField(kDeviceSampleFields, "flags")->description);
  const std::vector<std::pair<std::uint32_t, std::string>> faults = {
      {core::kFaultWatchdog, "0x1 watchdog"},
      {core::kFaultEStop, "0x2 e-stop"},
      {core::kFaultWorkspace, "0x4 workspace"},
      {core::kFaultVelocity, "0x8 velocity"},
      {core::kFaultForceClamp, "0x10 force clamped"},
      {core::kFaultSensor, "0x20 invalid force"},
      {core::kFaultOverrun, "0x40 loop overrun"},
      {core::kFaultLockstepDeadline, "0x80 lockstep"},
      {core::kFaultShutdown, "0x100 device stopping"},
  };
  std::uint32_t all = 0;
  for (const auto& [bit, words] : faults) {
    all |= bit;
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%x ", bit);
    EXPECT_EQ(words.rfind(hex, 0), 0u) << words;
    EXPECT_NE(text.find(words), std::string::npos) << words;
  }
  EXPECT_EQ(all, 0x1FFU);  // nine bits, none skipped
  EXPECT_LT(all, 1U << 24);
  EXPECT_NE(text.find("0 disabled"), std::string::npos);
  EXPECT_EQ(static_cast<int>(core::DeviceMode::kDisabled), 0);
  EXPECT_NE(text.find("1 enabled"), std::string::npos);
  EXPECT_EQ(static_cast<int>(core::DeviceMode::kEnabled), 1);
  EXPECT_NE(text.find("2 safe hold"), std::string::npos);
  EXPECT_EQ(static_cast<int>(core::DeviceMode::kSafeHold), 2);
}

struct Column {
  std::string name;
  std::string type;
  bool not_null = false;
};

std::vector<Column> TableInfo(Connection& c, const std::string& table) {
  Statement s(
      c, "SELECT name, type, \"notnull\" FROM pragma_table_info('" + table + "') ORDER BY cid");
  std::vector<Column> columns;
  while (s.Step()) columns.push_back({s.Text(0), s.Text(1), s.Int(2) != 0});
  return columns;
}

// The columns sqlite reports, from `first` on, are the fields in order, each of the SQL type its
// value type is stored as and NOT NULL exactly when it has no empty value.
template <typename Record>
void ExpectColumnsAre(const std::vector<Column>& columns, std::size_t first,
                      std::span<const Field<Record>> fields) {
  const std::size_t n = fields.size();
  ASSERT_EQ(columns.size(), first + n);
  for (std::size_t i = 0; i < n; ++i) {
    const Column& c = columns[first + i];
    const Field<Record>& f = fields[i];
    EXPECT_EQ(c.name, f.name);
    VisitFieldType(f, [&](auto type) {
      using T = typename decltype(type)::type;
      const bool optional = std::is_same_v<T, std::optional<double>> ||
                            std::is_same_v<T, std::optional<bool>> ||
                            std::is_same_v<T, std::optional<UtcTime>>;
      const bool real = std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>>;
      const bool text = std::is_same_v<T, std::string> || std::is_same_v<T, core::TrialStatus> ||
                        std::is_same_v<T, UtcTime> || std::is_same_v<T, std::optional<UtcTime>>;
      EXPECT_EQ(c.type, real ? "REAL" : text ? "TEXT" : "INTEGER") << f.name;
      // The row id is the one non-optional column sqlite does not mark NOT NULL.
      EXPECT_EQ(c.not_null, !optional && f.name != "trial_id") << f.name;
    });
  }
}

TEST(RecordFields, StoredColumnsAreTheTablesFieldsInOrder) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  Connection& c = db.connection();
  const std::vector<Column> samples = TableInfo(c, "samples");
  ASSERT_GE(samples.size(), 2u);
  EXPECT_EQ(samples[0].name, "trial_id");
  EXPECT_EQ(samples[1].name, "seq");
  ExpectColumnsAre<SampleRecord>(samples, 2, kSampleFields);
  // A later version's columns are added to the table made before: after the earlier ones.
  std::vector<Field<TrialRecord>> trials(kTrialFields.begin(), kTrialFields.end());
  std::stable_sort(trials.begin(), trials.end(),
                   [](const auto& a, const auto& b) { return a.since < b.since; });
  EXPECT_EQ(trials.back().name, "shadow_rejected_actions");
  ExpectColumnsAre<TrialRecord>(TableInfo(c, "trials"), 0, trials);
  const std::vector<Column> sessions = TableInfo(c, "sessions");
  ASSERT_EQ(sessions.size(), 12 + kSessionSetupFields.size());
  EXPECT_EQ(sessions[11].name, "software_version");
  ExpectColumnsAre<SessionSetup>(sessions, 12, kSessionSetupFields);
}

TEST(RecordFields, TrialTableHoldsTheMetricsAndTimingTablesAndReachesTheirMembers) {
  std::vector<std::string_view> names;
  for (const auto& f : kTrialFields) names.push_back(f.name);
  const auto at = std::find(names.begin(), names.end(), "success") - names.begin();
  for (std::size_t i = 0; i < kTrialMetricsFields.size(); ++i) {
    EXPECT_EQ(names.at(static_cast<std::size_t>(at) + i), kTrialMetricsFields[i].name);
  }
  for (std::size_t i = 0; i < kTimingQcFields.size(); ++i) {
    EXPECT_EQ(names.at(static_cast<std::size_t>(at) + kTrialMetricsFields.size() + i),
              kTimingQcFields[i].name);
  }
  // A const visit gives the stored number (empty while there are no metrics); another visit the
  // slot that makes the metrics.
  TrialRecord t;
  auto number = [&](std::string_view name) {
    std::optional<double> out;
    VisitField(*FindField(kTrialFields, name), std::as_const(t), [&](const auto& v) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, std::optional<double>>) {
        out = v;
      } else {
        ADD_FAILURE() << name << " is not a number";
      }
    });
    return out;
  };
  EXPECT_FALSE(number("success"));
  VisitField(*FindField(kTrialFields, "shadow_pra"), t, [](auto& v) {
    if constexpr (IsOptionalPartSlot<std::remove_cvref_t<decltype(v)>>::value) {
      v.Set(0.375, "shadow_pra");
    } else {
      ADD_FAILURE() << "shadow_pra is not a field of the optional metrics";
    }
  });
  VisitField(*FindField(kTrialFields, "overruns"), t, [](auto& v) {
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, std::optional<double>>) {
      v = 4.0;
    }
  });
  ASSERT_TRUE(t.metrics);
  EXPECT_EQ(t.metrics->shadow_pra, 0.375);
  EXPECT_FALSE(t.metrics->pra);
  EXPECT_EQ(t.timing.overruns, 4.0);
  // The flag as 1 or 0, a count as a number, an empty count as empty.
  EXPECT_EQ(number("success"), 0.0);
  t.metrics->success = true;
  t.metrics->actions = 7;
  EXPECT_EQ(number("success"), 1.0);
  EXPECT_EQ(number("actions"), 7.0);
  EXPECT_FALSE(number("rejected_actions"));
  t.metrics->rejected_actions = 2;
  EXPECT_EQ(number("rejected_actions"), 2.0);
}

// A record with a distinct value in every member, written by hand (not from the tables).
SampleRecord FullSample(bool present) {
  SampleRecord s;
  s.t_s = 1.25;
  s.theta_rad = -0.5;
  s.theta_dot_rad_s = 0.1 + 1e-12;
  s.x_c_m = 0.0625;
  s.x_c_dot_m_s = -3.5;
  s.u_user_m_s2 = 7.0 / 3.0;
  s.u_c_m_s2 = -1e-300;
  s.u_applied_m_s2 = 2.0 / 3.0;
  s.accepted = !present;
  if (present) {
    s.criterion_value = -0.75;
    s.shadow_accepted = false;
    s.shadow_value = 1e10;
  }
  s.handle_force_n = 12.5;
  return s;
}

void ExpectSameSample(const SampleRecord& got, const SampleRecord& want) {
  EXPECT_EQ(got.t_s, want.t_s);
  EXPECT_EQ(got.theta_rad, want.theta_rad);
  EXPECT_EQ(got.theta_dot_rad_s, want.theta_dot_rad_s);
  EXPECT_EQ(got.x_c_m, want.x_c_m);
  EXPECT_EQ(got.x_c_dot_m_s, want.x_c_dot_m_s);
  EXPECT_EQ(got.u_user_m_s2, want.u_user_m_s2);
  EXPECT_EQ(got.u_c_m_s2, want.u_c_m_s2);
  EXPECT_EQ(got.u_applied_m_s2, want.u_applied_m_s2);
  EXPECT_EQ(got.accepted, want.accepted);
  EXPECT_EQ(got.criterion_value, want.criterion_value);
  EXPECT_EQ(got.shadow_accepted, want.shadow_accepted);
  EXPECT_EQ(got.shadow_value, want.shadow_value);
  EXPECT_EQ(got.handle_force_n, want.handle_force_n);
}

// Every member set, stored or not.
core::DeviceSample FullDeviceSample(int i) {
  core::DeviceSample d;
  d.tick = 500 + i;
  d.time_s = 0.5 + 0.001 * i;
  d.p_m = 0.125 + i;
  d.v_mps = -0.25;
  d.a_mps2 = 3.0;
  d.measured_p_m = 0.124;
  d.force_n = {-7.5, 2.0, 1.0};
  d.cart_pos_m = 0.5;
  d.cart_vel_mps = -1.0;
  d.cart_acc_mps2 = 12.0;
  d.u_user_mps2 = 0.0625;
  d.accepted = false;
  d.mode = core::DeviceMode::kSafeHold;
  d.filter_mode = core::FilterMode::kRehome;
  d.rehome_done = true;
  d.faults = 0x000101U + static_cast<std::uint32_t>(i);
  d.command_seq = 77;
  return d;
}

// The stored members are back (the time within t_tol), the others at their defaults.
void ExpectSameDeviceSample(const core::DeviceSample& got, const core::DeviceSample& want,
                            double t_tol) {
  const core::DeviceSample none;
  EXPECT_NEAR(got.time_s, want.time_s, t_tol);
  EXPECT_EQ(got.p_m, want.p_m);
  EXPECT_EQ(got.v_mps, want.v_mps);
  EXPECT_EQ(got.a_mps2, want.a_mps2);
  EXPECT_EQ(got.force_n[0], want.force_n[0]);
  EXPECT_EQ(got.u_user_mps2, want.u_user_mps2);
  EXPECT_EQ(got.mode, want.mode);
  EXPECT_EQ(got.faults, want.faults);
  EXPECT_EQ(got.tick, none.tick);
  EXPECT_EQ(got.measured_p_m, none.measured_p_m);
  EXPECT_EQ(got.force_n[1], none.force_n[1]);
  EXPECT_EQ(got.force_n[2], none.force_n[2]);
  EXPECT_EQ(got.cart_pos_m, none.cart_pos_m);
  EXPECT_EQ(got.cart_vel_mps, none.cart_vel_mps);
  EXPECT_EQ(got.cart_acc_mps2, none.cart_acc_mps2);
  EXPECT_EQ(got.accepted, none.accepted);
  EXPECT_EQ(got.filter_mode, none.filter_mode);
  EXPECT_EQ(got.rehome_done, none.rehome_done);
  EXPECT_EQ(got.command_seq, none.command_seq);
}

void ExpectSameOutcome(const std::optional<core::TrialMetrics>& m, const TimingQc& q,
                       const TrialOutcome& want) {
  ASSERT_TRUE(m);
  ASSERT_TRUE(want.metrics);
  EXPECT_EQ(m->success, want.metrics->success);
  EXPECT_EQ(m->time_to_success_s, want.metrics->time_to_success_s);
  EXPECT_EQ(m->balance_time_s, want.metrics->balance_time_s);
  EXPECT_EQ(m->rms_error, want.metrics->rms_error);
  EXPECT_EQ(m->ergodic_metric, want.metrics->ergodic_metric);
  EXPECT_EQ(m->actions, want.metrics->actions);
  EXPECT_EQ(m->pra, want.metrics->pra);
  EXPECT_EQ(m->rejected_actions, want.metrics->rejected_actions);
  EXPECT_EQ(m->shadow_pra, want.metrics->shadow_pra);
  EXPECT_EQ(m->shadow_rejected_actions, want.metrics->shadow_rejected_actions);
  EXPECT_EQ(q.ticks, want.timing.ticks);
  EXPECT_EQ(q.tick_period_mean_s, want.timing.tick_period_mean_s);
  EXPECT_EQ(q.tick_jitter_p99_s, want.timing.tick_jitter_p99_s);
  EXPECT_EQ(q.tick_jitter_max_s, want.timing.tick_jitter_max_s);
  EXPECT_EQ(q.overruns, want.timing.overruns);
  EXPECT_EQ(q.device_round_trip_p99_s, want.timing.device_round_trip_p99_s);
}

TEST(RecordFields, EveryFieldOfEveryRecordSurvivesTheDatabaseTheRecoveryFileAndTheChunks) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  const SessionRecord session = MakeSession(db, MakeParticipant(db, study.id, "P1").id);
  // The session's setup.
  const SessionRecord stored = db.GetSession(session.id);
  EXPECT_EQ(stored.setup.arm_mass_kg, 2.5);
  EXPECT_EQ(stored.setup.shoulder_x_m, -0.1);
  EXPECT_EQ(stored.setup.shoulder_y_m, 0.35);
  EXPECT_EQ(stored.setup.shoulder_z_m, 0.0);
  EXPECT_EQ(stored.setup.limit_left_m, -0.25);
  EXPECT_EQ(stored.setup.limit_right_m, 0.25);
  EXPECT_EQ(stored.setup.k_cart, 4.0);
  EXPECT_EQ(stored.setup.extra_json, R"({"chair_height_cm": 48})");

  // The trial row at its start and its end.
  TrialRecord trial = MakeTrial(session.id, 2, 3, 4);
  trial.started_at = UtcTime(std::chrono::milliseconds(1'780'000'000'125));
  const std::int64_t id = db.BeginTrial(trial);
  const TrialRecord begun = db.GetTrial(id);
  EXPECT_EQ(begun.id, id);
  EXPECT_EQ(begun.session_id, session.id);
  EXPECT_EQ(begun.set_number, 2);
  EXPECT_EQ(begun.trial_number, 3);
  EXPECT_EQ(begun.attempt, 4);
  EXPECT_EQ(begun.assistance, "mig");
  EXPECT_EQ(begun.shadow_criterion, "mig");
  EXPECT_EQ(begun.parameters_json, trial.parameters_json);
  EXPECT_EQ(begun.started_at, trial.started_at);
  EXPECT_FALSE(begun.ended_at);
  EXPECT_EQ(begun.status, core::TrialStatus::kRunning);
  EXPECT_EQ(begun.status_reason, "");
  EXPECT_FALSE(begun.metrics);
  EXPECT_FALSE(begun.timing.ticks);
  EXPECT_EQ(begun.samples_dropped, 0);

  const std::vector<SampleRecord> samples = {FullSample(true), FullSample(false)};
  std::vector<core::DeviceSample> device;
  for (int i = 0; i < 3; ++i) device.push_back(FullDeviceSample(i));
  const DeviceSampleChunk chunk = EncodeDeviceChunk(device, DeviceEncoding::kRawFloat32);
  db.AppendSamples(id, 0, samples, &chunk, 0);
  const std::vector<SampleRecord> loaded = db.LoadSamples(id);
  ASSERT_EQ(loaded.size(), 2u);
  ExpectSameSample(loaded[0], samples[0]);
  ExpectSameSample(loaded[1], samples[1]);
  const std::vector<core::DeviceSample> loaded_device = db.LoadDeviceSamples(id);
  ASSERT_EQ(loaded_device.size(), 3u);
  // Times go through a float32 offset from the chunk's first time.
  for (int i = 0; i < 3; ++i) ExpectSameDeviceSample(loaded_device[i], device[i], 1e-7);

  TrialOutcome outcome = MakeOutcome(4);
  outcome.status = core::TrialStatus::kAborted;
  outcome.reason = "e-stop";
  outcome.ended_at = UtcTime(std::chrono::milliseconds(1'780'000'030'500));
  db.EndTrial(id, outcome);
  const TrialRecord ended = db.GetTrial(id);
  EXPECT_EQ(ended.ended_at, outcome.ended_at);
  EXPECT_EQ(ended.status, core::TrialStatus::kAborted);
  EXPECT_EQ(ended.status_reason, "e-stop");
  ExpectSameOutcome(ended.metrics, ended.timing, outcome);
  EXPECT_EQ(ended.started_at, trial.started_at);

  // The recovery file: exact samples, the end, the row.
  RecoveryData data;
  data.trial_id = 0;
  data.row = trial;
  data.session_id = session.id;
  data.set_number = 2;
  data.trial_number = 3;
  data.attempt = 4;
  data.samples = samples;
  data.device_samples = device;
  data.outcome = outcome;
  data.samples_dropped = 5;
  data.device_samples_dropped = 6;
  const RecoveryData back = DecodeRecoveryFile(EncodeRecoveryFile(data), "test");
  ASSERT_EQ(back.samples.size(), 2u);
  ExpectSameSample(back.samples[0], samples[0]);
  ExpectSameSample(back.samples[1], samples[1]);
  ASSERT_EQ(back.device_samples.size(), 3u);
  for (int i = 0; i < 3; ++i) ExpectSameDeviceSample(back.device_samples[i], device[i], 0.0);
  ASSERT_TRUE(back.outcome);
  ExpectSameOutcome(back.outcome->metrics, back.outcome->timing, outcome);
  EXPECT_EQ(back.samples_dropped, 5);
  EXPECT_EQ(back.device_samples_dropped, 6);

  // The deflated chunk gives the raw chunk's samples.
  const std::vector<core::DeviceSample> inflated =
      DecodeDeviceChunk(EncodeDeviceChunk(device, DeviceEncoding::kZlibFloat32));
  ASSERT_EQ(inflated.size(), 3u);
  for (int i = 0; i < 3; ++i) ExpectSameDeviceSample(inflated[i], loaded_device[i], 0.0);
}

}  // namespace
}  // namespace hsc::storage
