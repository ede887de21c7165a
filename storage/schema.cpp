#include "hsc/storage/schema.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

namespace {

constexpr std::string_view kVersion1 = R"sql(
CREATE TABLE studies (
  study_id          INTEGER PRIMARY KEY,
  code              TEXT NOT NULL UNIQUE,
  title             TEXT NOT NULL,
  protocol_json     TEXT NOT NULL,
  protocol_sha256   TEXT NOT NULL,
  allocation_sha256 TEXT,
  created_at        TEXT NOT NULL
);
CREATE TABLE participants (
  participant_id    INTEGER PRIMARY KEY,
  study_id          INTEGER NOT NULL REFERENCES studies(study_id),
  code              TEXT NOT NULL,
  sex               TEXT NOT NULL,
  age_band          TEXT NOT NULL,
  handedness        TEXT NOT NULL,
  stratum           TEXT NOT NULL,
  group_code        TEXT,
  consent_version   TEXT NOT NULL,
  consent_at        TEXT NOT NULL,
  withdrawn_at      TEXT,
  withdrawal_reason TEXT,
  enrolled_at       TEXT NOT NULL,
  UNIQUE (study_id, code)
);
-- Concealed allocation rows: read one at a time, at enrolment, and never listed.
CREATE TABLE allocations (
  study_id       INTEGER NOT NULL REFERENCES studies(study_id),
  stratum        TEXT NOT NULL,
  sequence       INTEGER NOT NULL,
  group_code     TEXT NOT NULL,
  participant_id INTEGER REFERENCES participants(participant_id),
  revealed_at    TEXT,
  PRIMARY KEY (study_id, stratum, sequence)
);
CREATE TRIGGER allocations_no_delete BEFORE DELETE ON allocations
BEGIN SELECT RAISE(ABORT, 'allocations are permanent: DELETE refused'); END;
CREATE TRIGGER allocations_reveal_once BEFORE UPDATE ON allocations
WHEN OLD.participant_id IS NOT NULL
BEGIN SELECT RAISE(ABORT, 'a revealed allocation is permanent: UPDATE refused'); END;
CREATE TABLE sessions (
  session_id       INTEGER PRIMARY KEY,
  participant_id   INTEGER NOT NULL REFERENCES participants(participant_id),
  session_number   INTEGER NOT NULL,
  window_start     TEXT,
  window_end       TEXT,
  started_at       TEXT NOT NULL,
  ended_at         TEXT,
  status           TEXT NOT NULL
                   CHECK (status IN ('running', 'complete', 'aborted', 'incomplete')),
  status_reason    TEXT NOT NULL DEFAULT '',
  operator_name    TEXT NOT NULL,
  station          TEXT NOT NULL,
  software_version TEXT NOT NULL,
  arm_mass_kg      REAL,
  shoulder_x_m     REAL,
  shoulder_y_m     REAL,
  shoulder_z_m     REAL,
  limit_left_m     REAL,
  limit_right_m    REAL,
  k_cart           REAL,
  setup_json       TEXT NOT NULL DEFAULT '{}'
);
CREATE INDEX sessions_by_participant ON sessions(participant_id, session_number);
CREATE TABLE trials (
  trial_id           INTEGER PRIMARY KEY,
  session_id         INTEGER NOT NULL REFERENCES sessions(session_id),
  set_number         INTEGER NOT NULL,
  trial_number       INTEGER NOT NULL,
  attempt            INTEGER NOT NULL,
  assistance         TEXT NOT NULL,
  shadow_criterion   TEXT NOT NULL DEFAULT '',
  parameters_json    TEXT NOT NULL,
  started_at         TEXT NOT NULL,
  ended_at           TEXT,
  status             TEXT NOT NULL
                     CHECK (status IN ('running', 'complete', 'aborted', 'incomplete')),
  status_reason      TEXT NOT NULL DEFAULT '',
  success            REAL,
  time_to_success_s  REAL,
  balance_time_s     REAL,
  rms_error          REAL,
  ergodic_metric     REAL,
  pra                REAL,
  shadow_pra         REAL,
  actions            REAL,
  rejected_actions   REAL,
  ticks              REAL,
  tick_period_mean_s REAL,
  tick_jitter_p99_s  REAL,
  tick_jitter_max_s  REAL,
  overruns           REAL,
  device_round_trip_p99_s REAL,
  UNIQUE (session_id, set_number, trial_number, attempt)
);
CREATE INDEX trials_by_status ON trials(status);
CREATE TABLE samples (
  trial_id        INTEGER NOT NULL REFERENCES trials(trial_id),
  seq             INTEGER NOT NULL,
  t_s             REAL NOT NULL,
  theta_rad       REAL NOT NULL,
  theta_dot_rad_s REAL NOT NULL,
  x_c_m           REAL NOT NULL,
  x_c_dot_m_s     REAL NOT NULL,
  u_user_m_s2     REAL NOT NULL,
  u_c_m_s2        REAL NOT NULL,
  u_applied_m_s2  REAL NOT NULL,
  accepted        INTEGER NOT NULL,
  criterion_value REAL,
  shadow_accepted INTEGER,
  shadow_value    REAL,
  handle_force_n  REAL NOT NULL,
  PRIMARY KEY (trial_id, seq)
) WITHOUT ROWID;
CREATE TABLE events (
  event_id       INTEGER PRIMARY KEY,
  at             TEXT NOT NULL,
  who            TEXT NOT NULL,
  what           TEXT NOT NULL,
  why            TEXT NOT NULL DEFAULT '',
  study_id       INTEGER,
  participant_id INTEGER,
  session_id     INTEGER,
  trial_id       INTEGER,
  details_json   TEXT NOT NULL DEFAULT '{}'
);
CREATE TRIGGER events_no_update BEFORE UPDATE ON events
BEGIN SELECT RAISE(ABORT, 'events is an append-only audit log: UPDATE refused'); END;
CREATE TRIGGER events_no_delete BEFORE DELETE ON events
BEGIN SELECT RAISE(ABORT, 'events is an append-only audit log: DELETE refused'); END;
)sql";

constexpr std::string_view kVersion2 = R"sql(
ALTER TABLE participants ADD COLUMN synthetic_skill REAL;
ALTER TABLE trials ADD COLUMN samples_dropped INTEGER NOT NULL DEFAULT 0;
ALTER TABLE trials ADD COLUMN device_samples_dropped INTEGER NOT NULL DEFAULT 0;
CREATE TABLE device_samples (
  trial_id INTEGER NOT NULL REFERENCES trials(trial_id),
  chunk    INTEGER NOT NULL,
  t0_s     REAL NOT NULL,
  count    INTEGER NOT NULL,
  encoding TEXT NOT NULL CHECK (encoding IN ('f32le', 'zlib-f32le')),
  data     BLOB NOT NULL,
  PRIMARY KEY (trial_id, chunk)
) WITHOUT ROWID;
)sql";

}  // namespace

std::string_view MigrationSql(int to) {
  switch (to) {
    case 1:
      return kVersion1;
    case 2:
      return kVersion2;
    default:
      std::fprintf(stderr, "MigrationSql: no migration to schema version %d\n", to);
      std::abort();
  }
}

void Migrate(Connection& connection, int target) {
  if (target < 1 || target > kSchemaVersion) {
    std::fprintf(stderr, "Migrate: target version %d outside 1..%d\n", target, kSchemaVersion);
    std::abort();
  }
  const int found = static_cast<int>(connection.QueryInt("PRAGMA user_version"));
  if (found > target) {
    throw SchemaTooNewError("database " + connection.path().string() + " has schema version " +
                                std::to_string(found) + ", newer than version " +
                                std::to_string(target) +
                                " that this program supports; use a newer program",
                            found, target);
  }
  for (int to = found + 1; to <= target; ++to) {
    Transaction transaction(connection);
    connection.Exec(MigrationSql(to));
    connection.Exec("PRAGMA user_version = " + std::to_string(to));
    transaction.Commit();
  }
}

}  // namespace hsc::storage
