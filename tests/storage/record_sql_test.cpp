#include "hsc/storage/record_sql.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::storage {
namespace {

using hsc::test::TempDir;

// The lists the statements were written with by hand before the tables.
TEST(RecordSql, ColumnListsAreTheStatementsColumnsInTableOrder) {
  EXPECT_EQ(ColumnList<SampleRecord>(kSampleFields),
            "t_s, theta_rad, theta_dot_rad_s, x_c_m, x_c_dot_m_s, u_user_m_s2, u_c_m_s2, "
            "u_applied_m_s2, accepted, criterion_value, shadow_accepted, shadow_value, "
            "handle_force_n");
  EXPECT_EQ(Placeholders<SampleRecord>(kSampleFields), "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?");
  EXPECT_EQ(ColumnList<TrialRecord>(kTrialFields),
            "trial_id, session_id, set_number, trial_number, attempt, assistance, "
            "shadow_criterion, parameters_json, started_at, ended_at, status, status_reason, "
            "success, time_to_success_s, balance_time_s, rms_error, ergodic_metric, pra, "
            "shadow_pra, actions, rejected_actions, shadow_rejected_actions, ticks, "
            "tick_period_mean_s, tick_jitter_p99_s, tick_jitter_max_s, overruns, "
            "device_round_trip_p99_s, samples_dropped, device_samples_dropped");
  EXPECT_EQ(ColumnList<TrialRecord>(kTrialFields, FieldSet::kAtStart),
            "session_id, set_number, trial_number, attempt, assistance, shadow_criterion, "
            "parameters_json, started_at, status");
  EXPECT_EQ(Assignments<TrialRecord>(kTrialFields, FieldSet::kAtEnd, 2),
            "ended_at = ?2, status = ?3, status_reason = ?4, success = ?5, "
            "time_to_success_s = ?6, balance_time_s = ?7, rms_error = ?8, ergodic_metric = ?9, "
            "pra = ?10, shadow_pra = ?11, actions = ?12, rejected_actions = ?13, "
            "shadow_rejected_actions = ?14, ticks = ?15, tick_period_mean_s = ?16, "
            "tick_jitter_p99_s = ?17, tick_jitter_max_s = ?18, overruns = ?19, "
            "device_round_trip_p99_s = ?20, samples_dropped = ?21, device_samples_dropped = ?22");
  EXPECT_EQ(ColumnList<SessionSetup>(kSessionSetupFields),
            "arm_mass_kg, shoulder_x_m, shoulder_y_m, shoulder_z_m, limit_left_m, "
            "limit_right_m, k_cart, setup_json");
}

TEST(RecordSql, DeclarationsFollowTheValueTypeAndTheFieldsConstraints) {
  auto declaration = [](std::string_view name) {
    return ColumnDeclaration(*FindField(kTrialFields, name));
  };
  EXPECT_EQ(declaration("trial_id"), "INTEGER PRIMARY KEY");
  EXPECT_EQ(declaration("session_id"), "INTEGER NOT NULL REFERENCES sessions(session_id)");
  EXPECT_EQ(declaration("shadow_criterion"), "TEXT NOT NULL DEFAULT ''");
  EXPECT_EQ(declaration("ended_at"), "TEXT");
  EXPECT_EQ(declaration("pra"), "REAL");
  // The metrics are core's flag, counts and values, each stored as a number that is NULL while
  // the metrics are not computed.
  EXPECT_EQ(declaration("success"), "REAL");
  EXPECT_EQ(declaration("actions"), "REAL");
  EXPECT_EQ(declaration("shadow_rejected_actions"), "REAL");
  EXPECT_EQ(declaration("samples_dropped"), "INTEGER NOT NULL DEFAULT 0");
  EXPECT_EQ(ColumnDeclaration(*FindField(kTrialFields, "status"), 4),
            "TEXT NOT NULL\n    CHECK (status IN ('running', 'complete', 'aborted', "
            "'incomplete'))");
  EXPECT_EQ(ColumnDeclaration(*FindField(kSampleFields, "shadow_accepted")), "INTEGER");
  EXPECT_EQ(ColumnDeclaration(*FindField(kSampleFields, "accepted")), "INTEGER NOT NULL");
  EXPECT_EQ(ColumnDeclaration(*FindField(kSessionSetupFields, "setup_json")),
            "TEXT NOT NULL DEFAULT '{}'");
}

TEST(RecordSql, ColumnsAreCreatedByTheVersionThatAddedThem) {
  const std::string v1 = ColumnDefinitions<TrialRecord>(kTrialFields, 1, 18);
  const std::string v2 = ColumnDefinitions<TrialRecord>(kTrialFields, 2, 18);
  EXPECT_EQ(v1.find("samples_dropped"), std::string::npos);
  EXPECT_NE(v2.find("  device_samples_dropped INTEGER NOT NULL DEFAULT 0"), std::string::npos);
  EXPECT_EQ(v1.substr(0, 42), "  trial_id           INTEGER PRIMARY KEY,\n");
  EXPECT_EQ(AddedColumns<TrialRecord>("trials", kTrialFields, 2),
            "ALTER TABLE trials ADD COLUMN samples_dropped INTEGER NOT NULL DEFAULT 0;\n"
            "ALTER TABLE trials ADD COLUMN device_samples_dropped INTEGER NOT NULL DEFAULT 0;\n");
  EXPECT_EQ(AddedColumns<SampleRecord>("samples", kSampleFields, 2), "");
  EXPECT_EQ(v2.find("shadow_rejected_actions"), std::string::npos);
  EXPECT_EQ(AddedColumns<TrialRecord>("trials", kTrialFields, 3),
            "ALTER TABLE trials ADD COLUMN shadow_rejected_actions REAL;\n");
}

TEST(RecordSql, BoundFieldsReadBackAsTheyWere) {
  TempDir dir("hsc-storage");
  Connection c(dir / "scratch.db", true);
  c.Exec("CREATE TABLE t (\n" + ColumnDefinitions<TrialRecord>(kTrialFields, 3, 18) + "\n)");
  TrialRecord in;
  in.session_id = 9;
  in.set_number = 2;
  in.trial_number = 3;
  in.attempt = 4;
  in.assistance = "ocip";
  in.shadow_criterion = "mig";
  in.parameters_json = R"({"a": 1})";
  in.started_at = UtcTime(std::chrono::milliseconds(1'780'000'000'125));
  in.ended_at = UtcTime(std::chrono::milliseconds(1'780'000'030'250));
  in.status = core::TrialStatus::kIncomplete;
  in.status_reason = "power cut";
  core::TrialMetrics& m = in.metrics.emplace();
  m.success = true;
  m.time_to_success_s = 4.5;
  m.balance_time_s = 2.0;
  m.rms_error = 0.5;
  m.ergodic_metric = 0.125;
  m.actions = 12;
  m.pra = 0.25;
  m.rejected_actions = 3;
  in.timing.overruns = 3.0;
  in.samples_dropped = 7;
  in.device_samples_dropped = 8;
  {
    Statement insert(c, "INSERT INTO t (" + ColumnList<TrialRecord>(kTrialFields) + ") VALUES (" +
                            Placeholders<TrialRecord>(kTrialFields) + ")");
    in.id = 41;
    EXPECT_EQ(BindFields<TrialRecord>(insert, 1, kTrialFields, in), 1 + 30);
    insert.Run();
  }
  Statement select(c, "SELECT " + ColumnList<TrialRecord>(kTrialFields) + " FROM t");
  ASSERT_TRUE(select.Step());
  TrialRecord out;
  ReadFields<TrialRecord>(select, 0, kTrialFields, out);
  EXPECT_EQ(out.id, 41);
  EXPECT_EQ(out.session_id, 9);
  EXPECT_EQ(out.set_number, 2);
  EXPECT_EQ(out.trial_number, 3);
  EXPECT_EQ(out.attempt, 4);
  EXPECT_EQ(out.assistance, "ocip");
  EXPECT_EQ(out.shadow_criterion, "mig");
  EXPECT_EQ(out.parameters_json, in.parameters_json);
  EXPECT_EQ(out.started_at, in.started_at);
  EXPECT_EQ(out.ended_at, in.ended_at);
  EXPECT_EQ(out.status, core::TrialStatus::kIncomplete);
  EXPECT_EQ(out.status_reason, "power cut");
  ASSERT_TRUE(out.metrics);
  EXPECT_TRUE(out.metrics->success);
  EXPECT_EQ(out.metrics->time_to_success_s, 4.5);
  EXPECT_EQ(out.metrics->balance_time_s, 2.0);
  EXPECT_EQ(out.metrics->rms_error, 0.5);
  EXPECT_EQ(out.metrics->ergodic_metric, 0.125);
  EXPECT_EQ(out.metrics->actions, 12);
  EXPECT_EQ(out.metrics->pra, 0.25);
  EXPECT_EQ(out.metrics->rejected_actions, 3);
  EXPECT_FALSE(out.metrics->shadow_pra);
  EXPECT_FALSE(out.metrics->shadow_rejected_actions);
  EXPECT_EQ(out.timing.overruns, 3.0);
  EXPECT_FALSE(out.timing.ticks);
  EXPECT_EQ(out.samples_dropped, 7);
  EXPECT_EQ(out.device_samples_dropped, 8);
  // Stored as the text the CHECK accepts, times as ISO 8601 UTC.
  EXPECT_EQ(c.QueryTexts("SELECT status || ' ' || started_at FROM t").at(0),
            "incomplete 2026-05-28T20:26:40.125Z");
}

// A trial row with the metrics columns as given (NULL where empty) and the rest valid, read back.
TrialRecord ReadMetricsRow(Connection& c, const std::string& metrics_columns,
                           const std::string& metrics_values) {
  c.Exec("DELETE FROM t");
  c.Exec(
      "INSERT INTO t (trial_id, session_id, set_number, trial_number, attempt, assistance, "
      "parameters_json, started_at, status, samples_dropped, device_samples_dropped" +
      std::string(metrics_columns.empty() ? "" : ", ") + metrics_columns +
      ") VALUES (1, 1, 1, 1, 1, 'none', '{}', '2026-01-02T00:01:00.000Z', 'complete', 0, 0" +
      std::string(metrics_values.empty() ? "" : ", ") + metrics_values + ")");
  Statement select(c, "SELECT " + ColumnList<TrialRecord>(kTrialFields) + " FROM t");
  EXPECT_TRUE(select.Step());
  TrialRecord out;
  ReadFields<TrialRecord>(select, 0, kTrialFields, out);
  return out;
}

constexpr const char* kRequiredMetrics =
    "success, time_to_success_s, balance_time_s, rms_error, ergodic_metric, actions";

TEST(RecordSql, MetricsAreReadWholeOrNotAtAll) {
  TempDir dir("hsc-storage");
  Connection c(dir / "scratch.db", true);
  c.Exec("CREATE TABLE t (\n" + ColumnDefinitions<TrialRecord>(kTrialFields, 3, 18) + "\n)");
  // Every metrics column NULL: not computed.
  EXPECT_FALSE(ReadMetricsRow(c, "", "").metrics);
  // Without a criterion: the PRA and its counts are empty, the rest as stored.
  const TrialRecord none = ReadMetricsRow(c, kRequiredMetrics, "0.0, 30.0, 0.0, 0.7, 0.01, 0.0");
  ASSERT_TRUE(none.metrics);
  EXPECT_FALSE(none.metrics->success);
  EXPECT_EQ(none.metrics->time_to_success_s, 30.0);
  EXPECT_EQ(none.metrics->rms_error, 0.7);
  EXPECT_EQ(none.metrics->actions, 0);
  EXPECT_FALSE(none.metrics->pra);
  EXPECT_FALSE(none.metrics->rejected_actions);
  EXPECT_FALSE(none.metrics->shadow_rejected_actions);
}

TEST(RecordSql, MetricsThatAreNotWholeAreRefusedNamingTheColumn) {
  TempDir dir("hsc-storage");
  Connection c(dir / "scratch.db", true);
  c.Exec("CREATE TABLE t (\n" + ColumnDefinitions<TrialRecord>(kTrialFields, 3, 18) + "\n)");
  auto refusal = [&](const std::string& columns, const std::string& values) -> std::string {
    try {
      ReadMetricsRow(c, columns, values);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  // A PRA without the metrics it goes with: balance_time_s (and others) missing.
  const std::string partial = refusal("pra, rms_error", "0.25, 0.5");
  EXPECT_NE(partial.find("field success is empty"), std::string::npos) << partial;
  EXPECT_NE(partial.find("expected a number"), std::string::npos) << partial;
  // A flag that is not 0 or 1, a count that is not whole.
  const std::string flag = refusal(kRequiredMetrics, "0.5, 30.0, 0.0, 0.7, 0.01, 0.0");
  EXPECT_NE(flag.find("field success = 0.5"), std::string::npos) << flag;
  EXPECT_NE(flag.find("expected 0 or 1"), std::string::npos) << flag;
  const std::string count = refusal(std::string(kRequiredMetrics) + ", pra, rejected_actions",
                                    "1.0, 3.0, 1.0, 0.2, 0.01, 10.0, 0.25, 2.5");
  EXPECT_NE(count.find("field rejected_actions = 2.5"), std::string::npos) << count;
  EXPECT_NE(count.find("expected a whole number"), std::string::npos) << count;
}

}  // namespace
}  // namespace hsc::storage
