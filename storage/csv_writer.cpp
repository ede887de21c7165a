#include "hsc/storage/csv_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted.push_back('"');
    quoted.push_back(c);
  }
  quoted.push_back('"');
  return quoted;
}

std::string ShortestDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header)
    : path_(path), buffer_(1 << 16), columns_(header.size()) {
  out_.rdbuf()->pubsetbuf(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw StorageError("cannot create export file " + path.string());
  for (const std::string& name : header) Text(name);
  EndRow();
}

void CsvWriter::Separator() {
  if (field_ > 0) out_.put(',');
  ++field_;
}

CsvWriter& CsvWriter::Text(std::string_view text) {
  Separator();
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
    out_.write(text.data(), static_cast<std::streamsize>(text.size()));
  } else {
    const std::string quoted = CsvField(text);
    out_.write(quoted.data(), static_cast<std::streamsize>(quoted.size()));
  }
  return *this;
}

CsvWriter& CsvWriter::Number(double value) {
  Separator();
  if (!std::isfinite(value)) {
    const std::string text = ShortestDouble(value);
    out_.write(text.data(), static_cast<std::streamsize>(text.size()));
    return *this;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out_.write(buffer, result.ptr - buffer);
  return *this;
}

CsvWriter& CsvWriter::Number(std::optional<double> value) {
  return value ? Number(*value) : Empty();
}

CsvWriter& CsvWriter::Integer(std::int64_t value) {
  Separator();
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out_.write(buffer, result.ptr - buffer);
  return *this;
}

CsvWriter& CsvWriter::Integer(std::optional<std::int64_t> value) {
  return value ? Integer(*value) : Empty();
}

CsvWriter& CsvWriter::Empty() {
  Separator();
  return *this;
}

void CsvWriter::EndRow() {
  if (field_ != columns_) {
    std::fprintf(stderr, "CsvWriter: %s row has %zu fields, header has %zu\n", path_.c_str(),
                 field_, columns_);
    std::abort();
  }
  out_.write("\r\n", 2);
  field_ = 0;
}

std::uintmax_t CsvWriter::Close() {
  out_.close();
  if (out_.fail())
    throw StorageError("cannot write export file " + path_.string() + " (disk full?)");
  return std::filesystem::file_size(path_);
}

}  // namespace hsc::storage
