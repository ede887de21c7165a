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

namespace {

constexpr std::size_t kBlockBytes = std::size_t{1} << 16;

}  // namespace

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header)
    : path_(path), columns_(header.size()) {
  pending_.reserve(kBlockBytes + 1024);
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw StorageError("cannot create export file " + path.string());
  for (const std::string& name : header) Text(name);
  EndRow();
}

void CsvWriter::Append(std::string_view text) {
  pending_.append(text);
}

void CsvWriter::Flush() {
  out_.write(pending_.data(), static_cast<std::streamsize>(pending_.size()));
  pending_.clear();
}

void CsvWriter::Separator() {
  if (field_ > 0) pending_.push_back(',');
  ++field_;
}

CsvWriter& CsvWriter::Text(std::string_view text) {
  Separator();
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
    Append(text);
  } else {
    Append(CsvField(text));
  }
  return *this;
}

CsvWriter& CsvWriter::Number(double value) {
  Separator();
  if (!std::isfinite(value)) {
    Append(ShortestDouble(value));
    return *this;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  Append(std::string_view(buffer, static_cast<std::size_t>(result.ptr - buffer)));
  return *this;
}

CsvWriter& CsvWriter::Number(std::optional<double> value) {
  return value ? Number(*value) : Empty();
}

CsvWriter& CsvWriter::Integer(std::int64_t value) {
  Separator();
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  Append(std::string_view(buffer, static_cast<std::size_t>(result.ptr - buffer)));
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
  pending_.append("\r\n");
  field_ = 0;
  if (pending_.size() >= kBlockBytes) Flush();
}

std::uintmax_t CsvWriter::Close() {
  Flush();
  out_.close();
  if (out_.fail())
    throw StorageError("cannot write export file " + path_.string() + " (disk full?)");
  return std::filesystem::file_size(path_);
}

}  // namespace hsc::storage
