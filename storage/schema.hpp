#pragma once

#include <string>

namespace hsc::storage {

class Connection;

/// The schema version this program writes (`PRAGMA user_version`).
///   1: studies, allocations, participants, sessions, trials, samples, events (append-only)
///   2: device_samples (1 kHz BLOB chunks), participants.synthetic_skill, trials' dropped-sample
///      counts
///   3: trials.shadow_rejected_actions (filled in for the earlier trials where derivable)
///   4: samples.u_c_m_s2 may be NULL (the controller did not run: nothing in that tick used it)
inline constexpr int kSchemaVersion = 4;

/// The SQL that takes a database from version `to - 1` to version `to` (1 ≤ to ≤ kSchemaVersion).
/// The columns of sessions' setup, trials and samples come from the field tables
/// (record_fields.hpp), each created by the migration to its `since` version.
std::string MigrationSql(int to);

/// Applies the forward migrations from the file's `user_version` up to `target`, each step in
/// its own transaction with its version bump. Never goes backwards.
/// @throws SchemaTooNewError when the file is newer than `target`; StorageError on failure.
void Migrate(Connection& connection, int target = kSchemaVersion);

}  // namespace hsc::storage
