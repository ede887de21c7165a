#pragma once

#include <stdexcept>
#include <string>

namespace hsc::storage {

/// A database that cannot be used as asked: the message names the file, what was found and what
/// was expected.
class StorageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The file exists but is not an SQLite database, or fails its integrity check. It is never
/// written to.
class NotADatabaseError : public StorageError {
 public:
  using StorageError::StorageError;
};

/// The file's schema is newer than this program understands.
class SchemaTooNewError : public StorageError {
 public:
  SchemaTooNewError(const std::string& message, int found, int supported)
      : StorageError(message), found_(found), supported_(supported) {}
  int found() const { return found_; }
  int supported() const { return supported_; }

 private:
  int found_;
  int supported_;
};

/// Another program (or another Database in this one) holds the database for a session.
class DatabaseInUseError : public StorageError {
 public:
  using StorageError::StorageError;
};

/// The disk (or the database's page limit) is full; nothing committed before was harmed.
class DiskFullError : public StorageError {
 public:
  using StorageError::StorageError;
};

}  // namespace hsc::storage
