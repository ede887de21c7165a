#include "hsc/storage/record_sql.hpp"

#include <cstdio>
#include <cstdlib>
#include <type_traits>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/sqlite_connection.hpp"

namespace hsc::storage {

namespace {

template <typename Record>
bool In(const Field<Record>& field, FieldSet which) {
  switch (which) {
    case FieldSet::kAll:
      return true;
    case FieldSet::kAtStart:
      return (field.written & kWrittenAtStart) != 0;
    case FieldSet::kAtEnd:
      return (field.written & kWrittenAtEnd) != 0;
  }
  return false;
}

template <typename T>
inline constexpr bool kAlwaysFalse = false;

// The SQL type of a value type, and whether it may be NULL.
template <typename T>
constexpr std::string_view SqlType() {
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float> ||
                std::is_same_v<T, std::optional<double>>) {
    return "REAL";
  } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, int> ||
                       std::is_same_v<T, std::int64_t> || std::is_same_v<T, std::uint32_t> ||
                       std::is_same_v<T, std::optional<bool>> ||
                       std::is_same_v<T, std::optional<int>>) {
    return "INTEGER";
  } else if constexpr (std::is_same_v<T, std::string> || std::is_same_v<T, UtcTime> ||
                       std::is_same_v<T, std::optional<UtcTime>> ||
                       std::is_same_v<T, core::TrialStatus>) {
    return "TEXT";
  } else {
    static_assert(kAlwaysFalse<T>, "a field type without an SQL type");
  }
}

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};

}  // namespace

template <typename Record>
std::string ColumnList(std::span<const Field<Record>> fields, FieldSet which) {
  std::string out;
  for (const Field<Record>& f : fields) {
    if (!In(f, which)) continue;
    if (!out.empty()) out += ", ";
    out += f.name;
  }
  return out;
}

template <typename Record>
std::string Placeholders(std::span<const Field<Record>> fields, FieldSet which) {
  std::string out;
  for (const Field<Record>& f : fields) {
    if (!In(f, which)) continue;
    out += out.empty() ? "?" : ", ?";
  }
  return out;
}

template <typename Record>
std::string Assignments(std::span<const Field<Record>> fields, FieldSet which, int first_index) {
  std::string out;
  int index = first_index;
  for (const Field<Record>& f : fields) {
    if (!In(f, which)) continue;
    if (!out.empty()) out += ", ";
    out += std::string(f.name) + " = ?" + std::to_string(index++);
  }
  return out;
}

template <typename Record>
std::string ColumnDeclaration(const Field<Record>& field, std::size_t check_indent, int version) {
  return VisitFieldType(field, [&](auto type) {
    using T = typename decltype(type)::type;
    std::string out(SqlType<T>());
    const bool nullable = IsOptional<T>::value && field.optional_since <= version;
    // The row id (INTEGER PRIMARY KEY) is never NULL without saying so.
    if (!nullable && field.sql_constraint != "PRIMARY KEY") out += " NOT NULL";
    if (!field.sql_default.empty()) out += " DEFAULT " + std::string(field.sql_default);
    if (!field.sql_constraint.empty()) out += " " + std::string(field.sql_constraint);
    if constexpr (std::is_same_v<T, core::TrialStatus>) {
      out += "\n" + std::string(check_indent, ' ') + "CHECK (" + std::string(field.name) + " IN (";
      for (std::size_t i = 0; i < core::kTrialStatuses.size(); ++i) {
        out += std::string(i == 0 ? "'" : ", '") + std::string(ToString(core::kTrialStatuses[i])) +
               "'";
      }
      out += "))";
    }
    return out;
  });
}

template <typename Record>
std::string ColumnDefinitions(std::span<const Field<Record>> fields, int version,
                              std::size_t width) {
  std::string out;
  for (const Field<Record>& f : fields) {
    if (f.since > version) continue;
    if (!out.empty()) out += ",\n";
    const std::size_t pad = f.name.size() < width ? width - f.name.size() : 0;
    out += "  " + std::string(f.name) + std::string(pad + 1, ' ') +
           ColumnDeclaration(f, 2 + width + 1, version);
  }
  return out;
}

template <typename Record>
std::string AddedColumns(std::string_view table, std::span<const Field<Record>> fields,
                         int version) {
  std::string out;
  for (const Field<Record>& f : fields) {
    if (f.since != version) continue;
    out += "ALTER TABLE " + std::string(table) + " ADD COLUMN " + std::string(f.name) + " " +
           ColumnDeclaration(f, 1, version) + ";\n";
  }
  return out;
}

template <typename Record>
int BindFields(Statement& statement, int first_index, std::span<const Field<Record>> fields,
               const Record& record, FieldSet which) {
  int index = first_index;
  for (const Field<Record>& f : fields) {
    if (!In(f, which)) continue;
    VisitField(f, record, [&](const auto& value) {
      using T = std::remove_cvref_t<decltype(value)>;
      if constexpr (std::is_same_v<T, bool>) {
        statement.Bind(index, static_cast<std::int64_t>(value ? 1 : 0));
      } else if constexpr (std::is_same_v<T, std::optional<bool>>) {
        statement.Bind(index, value ? std::optional<std::int64_t>(*value ? 1 : 0) : std::nullopt);
      } else if constexpr (std::is_same_v<T, std::optional<int>>) {
        statement.Bind(index, value ? std::optional<std::int64_t>(*value) : std::nullopt);
      } else if constexpr (std::is_same_v<T, float>) {
        statement.Bind(index, static_cast<double>(value));
      } else if constexpr (std::is_same_v<T, std::uint32_t>) {
        statement.Bind(index, static_cast<std::int64_t>(value));
      } else if constexpr (std::is_same_v<T, UtcTime>) {
        statement.Bind(index, base::FormatUtc(value));
      } else if constexpr (std::is_same_v<T, std::optional<UtcTime>>) {
        if (value) {
          statement.Bind(index, base::FormatUtc(*value));
        } else {
          statement.BindNull(index);
        }
      } else if constexpr (std::is_same_v<T, core::TrialStatus>) {
        statement.Bind(index, ToString(value));
      } else {
        statement.Bind(index, value);
      }
    });
    ++index;
  }
  return index;
}

template <typename Record>
void ReadFields(const Statement& statement, int first_column, std::span<const Field<Record>> fields,
                Record& record) {
  ClearOptionalParts(fields, record);
  int column = first_column;
  for (const Field<Record>& f : fields) {
    VisitField(f, record, [&](auto& value) {
      using T = std::remove_cvref_t<decltype(value)>;
      if constexpr (std::is_same_v<T, double>) {
        value = statement.Real(column);
      } else if constexpr (std::is_same_v<T, float>) {
        value = static_cast<float>(statement.Real(column));
      } else if constexpr (std::is_same_v<T, bool>) {
        value = statement.Int(column) != 0;
      } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint32_t>) {
        value = static_cast<T>(statement.Int(column));
      } else if constexpr (std::is_same_v<T, std::int64_t>) {
        value = statement.Int(column);
      } else if constexpr (std::is_same_v<T, std::string>) {
        value = statement.Text(column);
      } else if constexpr (std::is_same_v<T, UtcTime>) {
        value = base::ParseUtc(statement.Text(column));
      } else if constexpr (std::is_same_v<T, std::optional<UtcTime>>) {
        if (!statement.IsNull(column)) value = base::ParseUtc(statement.Text(column));
      } else if constexpr (std::is_same_v<T, core::TrialStatus>) {
        value = core::ParseTrialStatus(statement.Text(column));
      } else if constexpr (std::is_same_v<T, std::optional<double>>) {
        value = statement.OptionalReal(column);
      } else if constexpr (std::is_same_v<T, std::optional<bool>>) {
        if (!statement.IsNull(column)) value = statement.Int(column) != 0;
      } else if constexpr (std::is_same_v<T, std::optional<int>>) {
        if (!statement.IsNull(column)) value = static_cast<int>(statement.Int(column));
      } else if constexpr (IsOptionalPartSlot<T>::value) {
        if (!statement.IsNull(column)) value.Set(statement.Real(column), f.name);
      } else {
        static_assert(kAlwaysFalse<T>, "a field type that cannot be read");
      }
    });
    ++column;
  }
  CheckOptionalParts(fields, record, [&](std::size_t i) {
    return statement.IsNull(first_column + static_cast<int>(i));
  });
}

#define HSC_RECORD_SQL(Record)                                                              \
  template std::string ColumnList(std::span<const Field<Record>>, FieldSet);                \
  template std::string Placeholders(std::span<const Field<Record>>, FieldSet);              \
  template std::string Assignments(std::span<const Field<Record>>, FieldSet, int);          \
  template std::string ColumnDeclaration(const Field<Record>&, std::size_t, int);           \
  template std::string ColumnDefinitions(std::span<const Field<Record>>, int, std::size_t); \
  template std::string AddedColumns(std::string_view, std::span<const Field<Record>>, int); \
  template int BindFields(Statement&, int, std::span<const Field<Record>>, const Record&,   \
                          FieldSet);                                                        \
  template void ReadFields(const Statement&, int, std::span<const Field<Record>>, Record&);

HSC_RECORD_SQL(SampleRecord)
HSC_RECORD_SQL(TrialRecord)
HSC_RECORD_SQL(SessionSetup)

#undef HSC_RECORD_SQL

}  // namespace hsc::storage
