#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

/// A thin RAII layer over the SQLite C API, used inside storage only. Errors become
/// StorageError (DiskFullError for SQLITE_FULL) naming the file and the operation.
namespace hsc::storage {

class Connection;

/// A prepared statement. Bind indices are 1-based, column indices 0-based (as in SQLite).
class Statement {
 public:
  Statement(Connection& connection, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<std::int64_t>(value)); }
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view text);
  Statement& Bind(int index, const char* text) { return Bind(index, std::string_view(text)); }
  Statement& Bind(int index, const std::string& text) {
    return Bind(index, std::string_view(text));
  }
  Statement& Bind(int index, std::optional<double> value);
  Statement& Bind(int index, std::optional<std::int64_t> value);
  Statement& BindBlob(int index, std::span<const std::uint8_t> bytes);
  Statement& BindNull(int index);

  /// Runs one step: true when a row is available.
  bool Step();
  /// Steps to completion, expecting no rows.
  void Run();
  /// Ready to run again; bindings are kept.
  void Reset();

  bool IsNull(int column) const;
  std::int64_t Int(int column) const;
  double Real(int column) const;
  std::string Text(int column) const;
  std::optional<double> OptionalReal(int column) const;
  std::optional<std::int64_t> OptionalInt(int column) const;
  std::vector<std::uint8_t> Blob(int column) const;

 private:
  Connection& connection_;
  sqlite3_stmt* statement_ = nullptr;
};

/// One connection to one database file.
class Connection {
 public:
  /// Opens `path` read-write; creates it only when `create` is true.
  /// @throws StorageError naming the file and SQLite's reason.
  Connection(const std::filesystem::path& path, bool create);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Runs one or more statements without results.
  void Exec(std::string_view sql);
  /// The single integer result of `sql` (e.g. a PRAGMA).
  std::int64_t QueryInt(std::string_view sql);
  /// The first column of every row of `sql`, as text.
  std::vector<std::string> QueryTexts(std::string_view sql);
  std::int64_t LastInsertId() const;
  int Changes() const;
  /// True when SQLite could open the file for reading only.
  bool ReadOnly() const;

  /// Throws the StorageError for SQLite result `code` of `what`.
  [[noreturn]] void Fail(int code, std::string_view what) const;

  const std::filesystem::path& path() const { return path_; }
  sqlite3* handle() const { return db_; }

 private:
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

/// BEGIN IMMEDIATE … COMMIT; rolls back when destroyed uncommitted.
class Transaction {
 public:
  explicit Transaction(Connection& connection);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Connection& connection_;
  bool open_ = true;
};

}  // namespace hsc::storage
