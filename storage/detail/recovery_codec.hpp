#pragma once

// The pieces a recovery file is made of (storage/README.md, "Recovery files"): little-endian
// numbers, the CRC-32, the filter and device sample layouts derived from their field tables, the
// trial row's fields and a trial's end as JSON, and the files' names. Internal to storage.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hsc/storage/record_fields.hpp"
#include "hsc/storage/records.hpp"

namespace hsc::storage::detail {

// The sample layouts come from the field tables (ARCHITECTURE §5, record_fields.hpp): a filter
// sample is its f64 values (an absent optional as 0) in table order, then one byte of flag bits
// in table order (a bool: its value; an optional double: present; an optional bool: present,
// then its value); a device sample is its f64, f32 and u32 values in table order.
constexpr std::size_t SampleFlagBits() {
  std::size_t bits = 0;
  for (const auto& f : kSampleFields) {
    if (Holds<bool>(f) || Holds<std::optional<double>>(f)) bits += 1;
    if (Holds<std::optional<bool>>(f)) bits += 2;
  }
  return bits;
}
constexpr std::size_t SampleBytes() {
  std::size_t bytes = 0;
  for (const auto& f : kSampleFields) {
    if (Holds<double>(f) || Holds<std::optional<double>>(f)) bytes += 8;
  }
  return bytes + (SampleFlagBits() + 7) / 8;
}
constexpr std::size_t DeviceBytes() {
  std::size_t bytes = 0;
  for (const auto& f : kDeviceSampleFields) {
    bytes += Holds<double>(f) ? 8 : Holds<float>(f) || Holds<std::uint32_t>(f) ? 4 : 0;
  }
  return bytes;
}
constexpr std::size_t kSampleBytes = SampleBytes();
constexpr std::size_t kDeviceBytes = DeviceBytes();
static_assert(SampleFlagBits() <= 8, "the filter sample's flag bits are one byte");
static_assert(kSampleBytes == 11 * 8 + 1 && kDeviceBytes == 8 + 5 * 4 + 4,
              "recovery file formats 1 and 2 (storage/README.md); a new layout is a new version");

/// The schema version of the programs that first wrote recovery format 1. The metadata names the
/// trial row's fields by their field tables; a field a later version added may be absent from a
/// file (it keeps its default then, as the column of an older row is NULL or its DEFAULT).
constexpr int kFormat1Schema = 2;

/// The trial row fields that a file's `row` carries, beside the key (kTrialKeyFields) in its
/// `trial`: those the writer inserts a row with and writes only then (not the status, which is
/// `running` at the insert), in table order.
constexpr std::size_t RowFieldCount() {
  std::size_t n = 0;
  for (const auto& f : kTrialFields) {
    n += f.written == kWrittenAtStart && !HasField(kTrialKeyFields, f.name) ? 1 : 0;
  }
  return n;
}
constexpr std::array<Field<TrialRecord>, RowFieldCount()> RowFields() {
  std::array<Field<TrialRecord>, RowFieldCount()> out{};
  std::size_t at = 0;
  for (const auto& f : kTrialFields) {
    if (f.written == kWrittenAtStart && !HasField(kTrialKeyFields, f.name)) {
      out[at++] = f;
    }
  }
  return out;
}
inline constexpr auto kRowFields = RowFields();

constexpr const char* kExtension = ".hscrec";
constexpr const char* kTempExtension = ".hscrec.tmp";

/// Appends little-endian numbers and bytes to a buffer.
class Writer {
 public:
  explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
  void U8(std::uint8_t v) { out_.push_back(v); }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void I64(std::int64_t v) { U64(static_cast<std::uint64_t>(v)); }
  void F64(double v) { U64(std::bit_cast<std::uint64_t>(v)); }
  void F32(float v) { U32(std::bit_cast<std::uint32_t>(v)); }
  void Bytes(const std::string& text) {
    for (char c : text) out_.push_back(static_cast<std::uint8_t>(c));
  }

 private:
  std::vector<std::uint8_t>& out_;
};

/// Reads little-endian numbers and bytes from a buffer the caller has checked is long enough.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t U8() { return in_[at_++]; }
  std::uint32_t U32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(in_[at_++]) << (8 * i);
    return v;
  }
  std::uint64_t U64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(in_[at_++]) << (8 * i);
    return v;
  }
  std::int64_t I64() { return static_cast<std::int64_t>(U64()); }
  double F64() { return std::bit_cast<double>(U64()); }
  float F32() { return std::bit_cast<float>(U32()); }
  std::string Text(std::size_t n) {
    std::string text(reinterpret_cast<const char*>(in_.data() + at_), n);
    at_ += n;
    return text;
  }
  void Skip(std::size_t n) { at_ += n; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t at_ = 0;
};

/// CRC-32 (zlib's) of `bytes`.
std::uint32_t Crc32(std::span<const std::uint8_t> bytes);

/// One filter sample in its layout (kSampleBytes).
void PutSample(Writer& w, const SampleRecord& s);
SampleRecord GetSample(Reader& r);

/// One device sample in its layout (kDeviceBytes).
void PutDeviceSample(Writer& w, const core::DeviceSample& d);
core::DeviceSample GetDeviceSample(Reader& r);

/// Fields of a trial as the metadata holds them: an object with a key per field name, a time as
/// its ISO 8601 text, a status as its word, a flag or count of the metrics as a number, an empty
/// value (metrics not computed, no PRA) as null.
nlohmann::json TrialFieldsJson(std::span<const Field<TrialRecord>> fields, const TrialRecord& t);
/// Sets the fields of `t` from such an object; a field newer than kFormat1Schema may be absent
/// and keeps its value.
/// @throws nlohmann::json::exception for a field absent or not of its type; std::invalid_argument
/// for a value its field cannot hold (an unknown status or time, metrics not whole).
void TrialFieldsFromJson(std::span<const Field<TrialRecord>> fields, const nlohmann::json& j,
                         TrialRecord& t);

/// A trial's end as the recovery file's metadata holds it (an unset end time as now).
nlohmann::json OutcomeJson(const TrialOutcome& o);
/// @throws nlohmann::json::exception or std::invalid_argument for metadata not as expected.
TrialOutcome OutcomeFromJson(const nlohmann::json& j);

}  // namespace hsc::storage::detail
