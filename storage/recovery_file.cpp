#include "hsc/storage/recovery_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/detail/durable_file.hpp"
#include "hsc/storage/detail/recovery_codec.hpp"

// A recovery file's format (storage/README.md, "Recovery files"): its header, metadata, samples
// and checksum, encoded and checked; written atomically and read back. The byte and sample codec
// is detail/recovery_codec, the import at an open recovery_import.cpp.

namespace hsc::storage {

namespace fs = std::filesystem;

using detail::Crc32;
using detail::GetDeviceSample;
using detail::GetSample;
using detail::kDeviceBytes;
using detail::kExtension;
using detail::kRowFields;
using detail::kSampleBytes;
using detail::OutcomeFromJson;
using detail::OutcomeJson;
using detail::PutDeviceSample;
using detail::PutSample;
using detail::Reader;
using detail::SyncDirectory;
using detail::SystemError;
using detail::TrialFieldsFromJson;
using detail::TrialFieldsJson;
using detail::WriteNewFile;
using detail::Writer;

namespace {

// The layout is documented in storage/README.md ("Recovery files"); keep both in step.
constexpr char kMagic[8] = {'H', 'S', 'C', 'R', 'E', 'C', '\r', '\n'};
// Version 2 is version 1's layout with one more flag bit (u_c absent), which a version-1 file
// leaves 0: this program reads both and writes 2, which a program that knows only 1 refuses
// rather than read an absent u_c as 0.
constexpr std::uint32_t kVersion = 2;
constexpr std::uint32_t kOldestVersion = 1;
constexpr std::size_t kHeaderBytes = 64;
constexpr std::size_t kCrcBytes = 4;
constexpr std::uint32_t kHasOutcome = 1U << 0;
constexpr std::uint32_t kZlibDevice = 1U << 8;

// The trial a file's data is of, as a trial row with only its key set.
TrialRecord KeyOf(const RecoveryData& data) {
  TrialRecord key;
  key.session_id = data.session_id;
  key.set_number = data.set_number;
  key.trial_number = data.trial_number;
  key.attempt = data.attempt;
  return key;
}

}  // namespace

fs::path RecoveryDirectory(const fs::path& database) {
  return fs::path(database.string() + ".recovery");
}

std::vector<std::uint8_t> EncodeRecoveryFile(const RecoveryData& data) {
  nlohmann::json meta = {{"trial_id", data.trial_id},
                         {"reason", data.reason},
                         {"written_at", base::FormatUtc(base::NowUtc())}};
  // The trial row's fields go by their field table (record_fields.hpp): `trial` its key, `row`
  // the rest of what its insert writes, the dropped counts at the top level beside `outcome`.
  if (data.row) {
    meta["trial"] = TrialFieldsJson(kTrialKeyFields, *data.row);
    meta["row"] = TrialFieldsJson(kRowFields, *data.row);
  } else if (data.session_id != 0) {
    meta["trial"] = TrialFieldsJson(kTrialKeyFields, KeyOf(data));
  }
  if (data.outcome) {
    meta["outcome"] = OutcomeJson(*data.outcome);
    TrialRecord dropped;
    dropped.samples_dropped = data.samples_dropped;
    dropped.device_samples_dropped = data.device_samples_dropped;
    meta.update(TrialFieldsJson(detail::kTrialDropped, dropped));
  }
  const std::string meta_text = meta.dump();
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderBytes + meta_text.size() + data.samples.size() * kSampleBytes +
              data.device_samples.size() * kDeviceBytes + kCrcBytes);
  Writer w(out);
  for (char c : kMagic) w.U8(static_cast<std::uint8_t>(c));
  w.U32(kVersion);
  std::uint32_t flags = 0;
  if (data.outcome) flags |= kHasOutcome;
  if (data.device_encoding == DeviceEncoding::kZlibFloat32) flags |= kZlibDevice;
  w.U32(flags);
  w.I64(data.trial_id);
  w.I64(data.first_seq);
  w.U64(data.samples.size());
  w.I64(data.first_device_index);
  w.U64(data.device_samples.size());
  w.U64(meta_text.size());
  w.Bytes(meta_text);
  for (const SampleRecord& s : data.samples) PutSample(w, s);
  for (const core::DeviceSample& d : data.device_samples) PutDeviceSample(w, d);
  w.U32(Crc32(out));
  return out;
}

RecoveryData DecodeRecoveryFile(std::span<const std::uint8_t> bytes, const std::string& name) {
  auto fail = [&](const std::string& what) {
    throw RecoveryFileError("recovery file " + name + " " + what);
  };
  if (bytes.size() < kHeaderBytes + kCrcBytes) {
    fail("is " + std::to_string(bytes.size()) + " bytes long; expected at least " +
         std::to_string(kHeaderBytes + kCrcBytes) + " (a torn write?)");
  }
  if (!std::equal(std::begin(kMagic), std::end(kMagic), bytes.begin())) {
    fail("does not begin with the recovery file signature \"HSCREC\\r\\n\"");
  }
  Reader r(bytes);
  r.Skip(sizeof kMagic);
  const std::uint32_t version = r.U32();
  if (version < kOldestVersion || version > kVersion) {
    fail("has format version " + std::to_string(version) + "; this program reads versions " +
         std::to_string(kOldestVersion) + " to " + std::to_string(kVersion));
  }
  const std::uint32_t flags = r.U32();
  RecoveryData data;
  data.trial_id = r.I64();
  data.first_seq = r.I64();
  const std::uint64_t samples = r.U64();
  data.first_device_index = r.I64();
  const std::uint64_t device = r.U64();
  const std::uint64_t meta_bytes = r.U64();
  // Each count is bounded by the file size before any product is formed, so nothing overflows.
  const std::uint64_t size = bytes.size();
  if (samples > size / kSampleBytes || device > size / kDeviceBytes || meta_bytes > size ||
      kHeaderBytes + meta_bytes + samples * kSampleBytes + device * kDeviceBytes + kCrcBytes !=
          size) {
    fail("is " + std::to_string(size) + " bytes long, which does not match its header (" +
         std::to_string(samples) + " samples, " + std::to_string(device) +
         " device samples); a torn write?");
  }
  const std::span<const std::uint8_t> body = bytes.first(bytes.size() - kCrcBytes);
  Reader crc_reader(bytes.subspan(bytes.size() - kCrcBytes));
  const std::uint32_t stored_crc = crc_reader.U32();
  if (stored_crc != Crc32(body)) fail("fails its CRC-32 checksum (a torn or damaged file)");
  // Bounded so that first + count never overflows at the import.
  constexpr auto kMaxIndex = std::numeric_limits<std::int64_t>::max() / 2;
  if (data.first_seq < 0 || data.first_device_index < 0 || data.first_seq > kMaxIndex ||
      data.first_device_index > kMaxIndex) {
    fail("has a first seq or device index out of range (" + std::to_string(data.first_seq) + ", " +
         std::to_string(data.first_device_index) + ")");
  }
  data.device_encoding =
      (flags & kZlibDevice) != 0 ? DeviceEncoding::kZlibFloat32 : DeviceEncoding::kRawFloat32;
  try {
    const auto meta = nlohmann::json::parse(r.Text(static_cast<std::size_t>(meta_bytes)));
    if (meta.at("trial_id").get<std::int64_t>() != data.trial_id) {
      fail("names two different trials in its header and its metadata");
    }
    data.reason = meta.value("reason", std::string());
    if (meta.contains("trial")) {
      TrialRecord key;
      TrialFieldsFromJson(kTrialKeyFields, meta.at("trial"), key);
      data.session_id = key.session_id;
      data.set_number = key.set_number;
      data.trial_number = key.trial_number;
      data.attempt = key.attempt;
    }
    if (meta.contains("row")) {
      TrialRecord& t = data.row.emplace(KeyOf(data));
      TrialFieldsFromJson(kRowFields, meta.at("row"), t);
    }
    if (data.trial_id == 0 && !data.row) fail("names no trial and carries no trial row");
    if ((flags & kHasOutcome) != 0) {
      data.outcome = OutcomeFromJson(meta.at("outcome"));
      TrialRecord dropped;
      TrialFieldsFromJson(detail::kTrialDropped, meta, dropped);
      data.samples_dropped = dropped.samples_dropped;
      data.device_samples_dropped = dropped.device_samples_dropped;
    }
  } catch (const nlohmann::json::exception& e) {
    fail(std::string("has metadata that is not as expected: ") + e.what());
  } catch (const std::invalid_argument& e) {
    fail(std::string("has metadata that is not as expected: ") + e.what());
  }
  data.samples.resize(static_cast<std::size_t>(samples));
  for (SampleRecord& s : data.samples) s = GetSample(r);
  data.device_samples.resize(static_cast<std::size_t>(device));
  for (core::DeviceSample& d : data.device_samples) d = GetDeviceSample(r);
  return data;
}

fs::path WriteRecoveryFile(const fs::path& directory, const RecoveryData& data) {
  std::error_code error;
  if (!fs::is_directory(directory, error)) {
    if (!fs::create_directory(directory, error) && !fs::is_directory(directory)) {
      throw StorageError("cannot create the recovery directory " + directory.string() + ": " +
                         (error ? error.message() : std::string("a file of that name exists")));
    }
    SyncDirectory(directory.parent_path().empty() ? fs::path(".") : directory.parent_path());
  }
  const std::string stem = std::to_string(data.trial_id) + "-";
  int n = 1;
  auto taken = [&](int k) {
    const fs::path base = directory / (stem + std::to_string(k) + kExtension);
    return fs::exists(base) || fs::exists(base.string() + ".tmp") ||
           fs::exists(base.string() + ".bad");
  };
  while (taken(n)) ++n;
  const fs::path file = directory / (stem + std::to_string(n) + kExtension);
  const fs::path temp = file.string() + ".tmp";
  WriteNewFile(temp, EncodeRecoveryFile(data));
  if (::rename(temp.c_str(), file.c_str()) != 0) {
    const int rename_error = errno;
    ::unlink(temp.c_str());
    throw StorageError("cannot rename recovery file " + temp.string() + " to " + file.string() +
                       ": " + SystemError(rename_error));
  }
  SyncDirectory(directory);
  return file;
}

RecoveryData ReadRecoveryFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw StorageError("cannot read recovery file " + file.string());
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (in.bad()) throw StorageError("cannot read recovery file " + file.string());
  return DecodeRecoveryFile(bytes, file.string());
}

}  // namespace hsc::storage
