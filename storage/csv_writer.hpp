#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hsc::storage {

/// Writes one RFC 4180 CSV file: CRLF line ends, fields quoted when they hold a comma, quote,
/// CR or LF (quotes doubled), an empty field for a missing value. Numbers are written in the
/// shortest form that reads back to the same double. Rows are formatted into the writer's own
/// buffer and written to the file in blocks of about 64 KiB (a stream call per field cost an
/// export of a whole study about a tenth of its time).
class CsvWriter {
 public:
  /// Creates (truncates) `path` and writes the header row.
  /// @throws StorageError naming the file when it cannot be created.
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header);

  CsvWriter& Text(std::string_view text);
  CsvWriter& Number(double value);
  CsvWriter& Number(std::optional<double> value);
  CsvWriter& Integer(std::int64_t value);
  CsvWriter& Integer(std::optional<std::int64_t> value);
  CsvWriter& Empty();
  /// Ends the row. Aborts when the row has a different number of fields than the header.
  void EndRow();

  /// Flushes and closes; returns the file size in bytes.
  /// @throws StorageError when writing failed (e.g. the disk is full).
  std::uintmax_t Close();

 private:
  void Separator();
  void Append(std::string_view text);
  void Flush();

  std::filesystem::path path_;
  std::ofstream out_;
  std::string pending_;  // formatted, not yet written
  std::size_t columns_ = 0;
  std::size_t field_ = 0;
};

/// `text` as one RFC 4180 field (quoted when needed).
std::string CsvField(std::string_view text);

/// The shortest decimal text that reads back to exactly `value` ("nan", "inf", "-inf" for
/// non-finite values).
std::string ShortestDouble(double value);

}  // namespace hsc::storage
