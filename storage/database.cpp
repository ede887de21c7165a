#include "hsc/storage/database.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <utility>

#include "hsc/base/sha256.hpp"
#include "hsc/base/utc_time.hpp"
#include "hsc/storage/database_lock.hpp"
#include "hsc/storage/schema.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_store.hpp"

// Opening a station's database (ARCHITECTURE §5): the checks that refuse what is not one, the
// lock, WAL and migration, then recovery (database_recovery.cpp); and the audit log and
// maintenance. Studies and enrolment are in database_enrolment.cpp, sessions and trials in
// database_sessions.cpp.

namespace hsc::storage {

namespace fs = std::filesystem;

namespace {

// Refuses, before SQLite touches it, a file that does not start as an SQLite database: SQLite
// would otherwise be asked to write a WAL header into someone's document.
void RequireSqliteHeader(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw StorageError("cannot read database " + path.string());
  char header[16] = {};
  file.read(header, sizeof header);
  const std::string found(header, static_cast<std::size_t>(file.gcount()));
  static const std::string kMagic("SQLite format 3\0", 16);
  if (found != kMagic) {
    std::string printable;
    for (char c : found) printable.push_back(c >= 32 && c < 127 ? c : '.');
    throw NotADatabaseError("file " + path.string() + " is not an SQLite database (it begins \"" +
                            printable + "\", expected \"SQLite format 3\"); it was left untouched");
  }
}

void CheckPath(const fs::path& path, bool create) {
  std::error_code error;
  if (fs::is_directory(path, error)) {
    throw StorageError("database path " + path.string() +
                       " is a directory; expected a database file");
  }
  const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(directory, error)) {
    throw StorageError("database " + path.string() + ": directory " + directory.string() +
                       " does not exist; expected an existing, writable directory");
  }
  if (::access(directory.c_str(), W_OK) != 0) {
    throw StorageError("database " + path.string() + ": directory " + directory.string() +
                       " is not writable; expected a writable directory (the database keeps its "
                       "journal and lock file beside it)");
  }
  if (fs::exists(path, error)) {
    if (::access(path.c_str(), R_OK | W_OK) != 0) {
      throw StorageError("database " + path.string() + " is not readable and writable");
    }
  } else if (!create) {
    throw StorageError("database " + path.string() + " does not exist");
  }
}

}  // namespace

void ConfigureConnection(Connection& connection) {
  const auto mode = connection.QueryTexts("PRAGMA journal_mode = WAL");
  if (mode.empty() || mode.front() != "wal") {
    throw StorageError("database " + connection.path().string() +
                       " does not accept journal_mode WAL (got \"" +
                       (mode.empty() ? std::string() : mode.front()) + "\")");
  }
  connection.Exec("PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON");
}

namespace {

// A file that is an SQLite database but not a station's (another program's tables, without our
// schema version; or a version without our tables) is refused before anything is written to it.
void RequireStationSchema(const fs::path& path, Connection& connection, int version) {
  std::vector<std::string> tables;
  try {
    tables = connection.QueryTexts(
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
        "ORDER BY name");
  } catch (const StorageError& e) {
    throw NotADatabaseError(
        "database " + path.string() +
        " is corrupt; it was left untouched (its schema cannot be read: " + e.what() + ")");
  }
  const auto has = [&tables](const char* name) {
    return std::find(tables.begin(), tables.end(), name) != tables.end();
  };
  const bool station = has("studies") && has("participants") && has("sessions") && has("trials") &&
                       has("samples") && has("events");
  if ((version == 0 && tables.empty()) || (version > 0 && station)) return;
  std::string found;
  for (std::size_t i = 0; i < tables.size() && i < 5; ++i) {
    found += (i == 0 ? "" : ", ") + tables[i];
  }
  if (tables.size() > 5) found += ", ...";
  throw NotADatabaseError("file " + path.string() + " is an SQLite database but not a station's " +
                          "(schema version " + std::to_string(version) +
                          ", tables: " + (found.empty() ? std::string("none") : found) +
                          "); it was left untouched. Expected a new or empty file, or a station "
                          "database made by `hsc init`");
}

}  // namespace

Database Database::Open(const fs::path& path, const OpenOptions& options) {
  CheckPath(path, options.create);
  auto lock = std::make_unique<DatabaseLock>(path, options.program);
  std::error_code error;
  const bool exists = fs::exists(path, error) && fs::file_size(path, error) > 0;
  if (exists) RequireSqliteHeader(path);
  auto connection = std::make_unique<Connection>(path, options.create);
  if (connection->ReadOnly()) {
    throw StorageError("database " + path.string() + " opened read-only; expected a writable file");
  }
  int version = 0;
  try {
    version = static_cast<int>(connection->QueryInt("PRAGMA user_version"));
  } catch (const StorageError& e) {
    throw NotADatabaseError("file " + path.string() +
                            " is not a usable SQLite database; it was left untouched (" + e.what() +
                            ")");
  }
  if (version > kSchemaVersion) {
    throw SchemaTooNewError("database " + path.string() + " has schema version " +
                                std::to_string(version) + ", newer than version " +
                                std::to_string(kSchemaVersion) +
                                " that this program supports; use a newer program",
                            version, kSchemaVersion);
  }
  if (exists) RequireStationSchema(path, *connection, version);
  if (exists && options.check_integrity) {
    std::vector<std::string> problems;
    try {
      problems = connection->QueryTexts("PRAGMA quick_check(5)");
    } catch (const StorageError& e) {
      problems = {e.what()};
    }
    if (problems.size() != 1 || problems.front() != "ok") {
      throw NotADatabaseError(
          "database " + path.string() + " is corrupt; it was left untouched (quick_check: " +
          (problems.empty() ? std::string("no answer") : problems.front()) + ")");
    }
  }
  ConfigureConnection(*connection);
  if (options.max_page_count) {
    connection->QueryTexts("PRAGMA max_page_count = " + std::to_string(*options.max_page_count));
  }
  Migrate(*connection);
  Database database(path, std::move(lock), std::move(connection));
  database.Recover();
  return database;
}

Database::Database(fs::path path, std::unique_ptr<DatabaseLock> lock,
                   std::unique_ptr<Connection> connection)
    : path_(std::move(path)), lock_(std::move(lock)), connection_(std::move(connection)) {}

Database::Database(Database&&) noexcept = default;
Database& Database::operator=(Database&&) noexcept = default;

Database::~Database() {
  // Statements first, then the connection, then the lock that guarded it.
  trial_store_.reset();
  connection_.reset();
  lock_.reset();
}

TrialStore& Database::trials() {
  if (!trial_store_) trial_store_ = std::make_unique<TrialStore>(*connection_);
  return *trial_store_;
}

int Database::schema_version() const {
  return static_cast<int>(connection_->QueryInt("PRAGMA user_version"));
}

// --- audit log -------------------------------------------------------------------------------

std::int64_t Database::AppendEvent(const AuditEvent& event) {
  return storage::AppendEvent(*connection_, event);
}

std::vector<AuditEvent> Database::ListEvents(const EventFilter& filter) {
  return ReadEvents(*connection_, filter);
}

// --- maintenance -----------------------------------------------------------------------------

std::vector<std::string> Database::IntegrityCheck() {
  return connection_->QueryTexts("PRAGMA integrity_check");
}

void Database::SetMaxPageCount(std::int64_t pages) {
  connection_->QueryTexts("PRAGMA max_page_count = " + std::to_string(pages));
}

}  // namespace hsc::storage
