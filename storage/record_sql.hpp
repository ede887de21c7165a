#pragma once

#include <limits>
#include <span>
#include <string>
#include <string_view>

#include "hsc/storage/record_fields.hpp"

/// The SQL of a field table (ARCHITECTURE §5): column lists, placeholders, the column definitions
/// of each schema version, and binding and reading a record's fields. Implemented for
/// SampleRecord, TrialRecord and SessionSetup.
namespace hsc::storage {

class Statement;

/// Which fields of a table a statement takes.
enum class FieldSet {
  kAll,      ///< every field (SELECT)
  kAtStart,  ///< the kWrittenAtStart fields (the row's INSERT)
  kAtEnd,    ///< the kWrittenAtEnd fields (a trial's end)
};

/// "a, b, c": the column names of the fields in `which`, in table order.
template <typename Record>
std::string ColumnList(std::span<const Field<Record>> fields, FieldSet which = FieldSet::kAll);

/// "?, ?, ?": one placeholder per field in `which`.
template <typename Record>
std::string Placeholders(std::span<const Field<Record>> fields, FieldSet which = FieldSet::kAll);

/// "a = ?k, b = ?k+1, …" for the fields in `which`, numbered from `first_index`.
template <typename Record>
std::string Assignments(std::span<const Field<Record>> fields, FieldSet which, int first_index);

/// The column's declaration at schema version `version` (by default the latest), e.g. "REAL NOT
/// NULL", "TEXT NOT NULL DEFAULT ''": NOT NULL unless the member is optional (and, for a member
/// that became optional later, its `optional_since` ≤ `version`). A check of an enumeration's
/// values goes on a line of its own indented by `check_indent` spaces.
template <typename Record>
std::string ColumnDeclaration(const Field<Record>& field, std::size_t check_indent = 1,
                              int version = std::numeric_limits<int>::max());

/// The column definitions of the fields with `since` ≤ `version`, one per line
/// ("  name<padded to width> declaration"), joined by ",\n", without a trailing separator.
template <typename Record>
std::string ColumnDefinitions(std::span<const Field<Record>> fields, int version,
                              std::size_t width);

/// "ALTER TABLE <table> ADD COLUMN <name> <declaration>;\n" for each field with `since` ==
/// `version`.
template <typename Record>
std::string AddedColumns(std::string_view table, std::span<const Field<Record>> fields,
                         int version);

/// Binds the fields in `which` of `record` from parameter `first_index` on; returns the next index.
template <typename Record>
int BindFields(Statement& statement, int first_index, std::span<const Field<Record>> fields,
               const Record& record, FieldSet which = FieldSet::kAll);

/// Reads every field of `record` from result columns `first_column`, `first_column + 1`, …; an
/// optional part (the metrics) is empty when all its columns are NULL.
/// @throws std::invalid_argument for a status or time the database should not hold, or an
/// optional part that is not whole (a flag not 0 or 1, a count not a whole number, a NULL for a
/// member it cannot be without beside columns that are not NULL), naming the column.
template <typename Record>
void ReadFields(const Statement& statement, int first_column, std::span<const Field<Record>> fields,
                Record& record);

}  // namespace hsc::storage
