#include "hsc/storage/recovery_file.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>
#include <type_traits>
#include <utility>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/audit_log.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/record_fields.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/trial_store.hpp"

namespace hsc::storage {

namespace fs = std::filesystem;

namespace {

// The layout is documented in storage/README.md ("Recovery files"); keep both in step.
constexpr char kMagic[8] = {'H', 'S', 'C', 'R', 'E', 'C', '\r', '\n'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 64;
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
              "recovery file format version 1 (storage/README.md); a new layout is a new version");
constexpr std::size_t kCrcBytes = 4;
constexpr std::uint32_t kHasOutcome = 1U << 0;
constexpr std::uint32_t kZlibDevice = 1U << 8;
// Device samples of an import go in chunks of this many (the writer's default chunk).
constexpr std::size_t kImportDeviceChunk = 1000;

constexpr const char* kExtension = ".hscrec";
constexpr const char* kTempExtension = ".hscrec.tmp";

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

std::uint32_t Crc32(std::span<const std::uint8_t> bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t at = 0;
  while (at < bytes.size()) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1U << 30);
    crc = crc32(crc, bytes.data() + at, static_cast<uInt>(n));
    at += n;
  }
  return static_cast<std::uint32_t>(crc);
}

void PutSample(Writer& w, const SampleRecord& s) {
  for (const auto& f : kSampleFields) {
    VisitField(f, s, [&](const auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, double>) {
        w.F64(v);
      } else if constexpr (std::is_same_v<T, std::optional<double>>) {
        w.F64(v.value_or(0.0));
      }
    });
  }
  std::uint8_t bits = 0;
  unsigned bit = 0;
  auto put = [&](bool value) {
    if (value) bits |= static_cast<std::uint8_t>(1U << bit);
    ++bit;
  };
  for (const auto& f : kSampleFields) {
    VisitField(f, s, [&](const auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, bool>) {
        put(v);
      } else if constexpr (std::is_same_v<T, std::optional<double>>) {
        put(v.has_value());
      } else if constexpr (std::is_same_v<T, std::optional<bool>>) {
        put(v.has_value());
        put(v.value_or(false));
      }
    });
  }
  w.U8(bits);
}

SampleRecord GetSample(Reader& r) {
  SampleRecord s;
  std::array<double, kSampleFields.size()> optional_values{};
  for (std::size_t i = 0; i < kSampleFields.size(); ++i) {
    VisitField(kSampleFields[i], s, [&](auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, double>) {
        v = r.F64();
      } else if constexpr (std::is_same_v<T, std::optional<double>>) {
        optional_values[i] = r.F64();
      }
    });
  }
  const std::uint8_t bits = r.U8();
  unsigned bit = 0;
  auto get = [&] { return (bits & (1U << bit++)) != 0; };
  for (std::size_t i = 0; i < kSampleFields.size(); ++i) {
    VisitField(kSampleFields[i], s, [&](auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, bool>) {
        v = get();
      } else if constexpr (std::is_same_v<T, std::optional<double>>) {
        if (get()) v = optional_values[i];
      } else if constexpr (std::is_same_v<T, std::optional<bool>>) {
        const bool present = get();
        const bool value = get();
        if (present) v = value;
      }
    });
  }
  return s;
}

void PutDeviceSample(Writer& w, const DeviceSample& d) {
  for (const auto& f : kDeviceSampleFields) {
    VisitField(f, d, [&](const auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, double>) {
        w.F64(v);
      } else if constexpr (std::is_same_v<T, float>) {
        w.F32(v);
      } else if constexpr (std::is_same_v<T, std::uint32_t>) {
        w.U32(v);
      }
    });
  }
}

DeviceSample GetDeviceSample(Reader& r) {
  DeviceSample d;
  for (const auto& f : kDeviceSampleFields) {
    VisitField(f, d, [&](auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, double>) {
        v = r.F64();
      } else if constexpr (std::is_same_v<T, float>) {
        v = r.F32();
      } else if constexpr (std::is_same_v<T, std::uint32_t>) {
        v = r.U32();
      }
    });
  }
  return d;
}

// The sample tables hold only the value types the layouts above write.
template <typename Record, std::size_t N, typename... Allowed>
constexpr bool OnlyTypes(const std::array<Field<Record>, N>& fields) {
  for (const auto& f : fields) {
    if (!(Holds<Allowed>(f) || ...)) return false;
  }
  return true;
}
static_assert(OnlyTypes<SampleRecord, kSampleFields.size(), double, bool, std::optional<double>,
                        std::optional<bool>>(kSampleFields));
static_assert(OnlyTypes<DeviceSample, kDeviceSampleFields.size(), double, float, std::uint32_t>(
    kDeviceSampleFields));

nlohmann::json OptionalJson(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

std::optional<double> OptionalFrom(const nlohmann::json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

template <typename Part, std::size_t N>
nlohmann::json PartJson(const std::array<Field<Part>, N>& fields, const Part& part) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : fields) {
    VisitField(f, part, [&](const auto& v) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, std::optional<double>>) {
        j[std::string(f.name)] = OptionalJson(v);
      }
    });
  }
  return j;
}

template <typename Part, std::size_t N>
void PartFromJson(const std::array<Field<Part>, N>& fields, const nlohmann::json& j, Part& part) {
  for (const auto& f : fields) {
    VisitField(f, part, [&](auto& v) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, std::optional<double>>) {
        v = OptionalFrom(j, std::string(f.name).c_str());
      }
    });
  }
}

nlohmann::json OutcomeJson(const TrialOutcome& o) {
  return {{"status", ToString(o.status)},
          {"reason", o.reason},
          {"ended_at", base::FormatUtc(o.ended_at == UtcTime{} ? base::NowUtc() : o.ended_at)},
          {"metrics", PartJson(kTrialMetricsFields, o.metrics)},
          {"timing", PartJson(kTimingQcFields, o.timing)},
          {"actor", {{"who", o.actor.who}, {"why", o.actor.why}}}};
}

TrialOutcome OutcomeFromJson(const nlohmann::json& j) {
  TrialOutcome o;
  o.status = ParseTrialStatus(j.at("status").get<std::string>());
  o.reason = j.at("reason").get<std::string>();
  o.ended_at = base::ParseUtc(j.at("ended_at").get<std::string>());
  PartFromJson(kTrialMetricsFields, j.at("metrics"), o.metrics);
  PartFromJson(kTimingQcFields, j.at("timing"), o.timing);
  o.actor.who = j.at("actor").at("who").get<std::string>();
  o.actor.why = j.at("actor").at("why").get<std::string>();
  return o;
}

std::string SystemError(int error) {
  return std::strerror(error);
}

void SyncDirectory(const fs::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    throw StorageError("cannot open directory " + directory.string() +
                       " to sync it: " + SystemError(errno));
  }
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0) {
    throw StorageError("cannot sync directory " + directory.string() + ": " + SystemError(error));
  }
}

// Writes all bytes to a new file and fsyncs it; removes the file on any failure.
void WriteNewFile(const fs::path& file, std::span<const std::uint8_t> bytes) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw StorageError("cannot create recovery file " + file.string() + ": " + SystemError(errno));
  }
  std::size_t at = 0;
  int error = 0;
  while (at < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + at, bytes.size() - at);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = errno;
      break;
    }
    at += static_cast<std::size_t>(n);
  }
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(file.c_str());
    throw StorageError("cannot write recovery file " + file.string() + " (" +
                       std::to_string(bytes.size()) + " bytes): " + SystemError(error));
  }
}

// (trial id, number) from "<trial>-<n>.hscrec…"; files named otherwise sort last.
std::tuple<std::int64_t, std::int64_t, std::string> SortKey(const fs::path& file) {
  const std::string name = file.filename().string();
  std::int64_t trial = 0;
  std::int64_t n = 0;
  const char* begin = name.data();
  const char* end = name.data() + name.size();
  auto [dash, e1] = std::from_chars(begin, end, trial);
  if (e1 == std::errc() && dash < end && *dash == '-') {
    auto [dot, e2] = std::from_chars(dash + 1, end, n);
    if (e2 == std::errc() && dot < end && *dot == '.') return {trial, n, name};
  }
  return {INT64_MAX, INT64_MAX, name};
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

fs::path SetAside(const fs::path& file) {
  fs::path target = file.string() + ".bad";
  for (int k = 2; fs::exists(target); ++k)
    target = file.string() + "." + std::to_string(k) + ".bad";
  fs::rename(file, target);
  SyncDirectory(file.parent_path());
  return target;
}

struct ImportCounts {
  std::int64_t samples_added = 0;
  std::int64_t samples_skipped = 0;
  std::int64_t device_added = 0;
  std::int64_t device_skipped = 0;
  bool outcome_applied = false;
};

// One file's import inside its own transaction. Returns why it was not imported when this
// database has no such trial (empty when it was imported).
// A file without a trial id carries the trial row: it is inserted first and data.trial_id set.
std::string ImportOne(Connection& c, TrialStore& store, const fs::path& file, RecoveryData& data,
                      ImportCounts& counts) {
  Transaction transaction(c);
  std::int64_t session_id = 0;
  std::string status;
  bool has_end = false;
  std::string row_note;
  if (data.trial_id == 0) {
    if (!data.row) return "recovery file " + file.string() + " names no trial; it is kept";
    // The row the writer could not insert. Found by its identity when an earlier import of this
    // file committed but could not delete it; inserted otherwise.
    Statement same(c,
                   "SELECT trial_id FROM trials WHERE session_id = ?1 AND set_number = ?2 AND "
                   "trial_number = ?3 AND attempt = ?4 AND started_at = ?5");
    same.Bind(1, data.row->session_id)
        .Bind(2, data.row->set_number)
        .Bind(3, data.row->trial_number)
        .Bind(4, data.row->attempt)
        .Bind(5, base::FormatUtc(data.row->started_at));
    if (same.Step()) {
      data.trial_id = same.Int(0);
    } else {
      try {
        data.trial_id = store.Begin(*data.row);
      } catch (const std::invalid_argument& e) {
        return "recovery file " + file.string() + " holds a trial row this database refuses (" +
               e.what() + "); it is kept";
      }
      row_note = ", whose row was not written when it ran (" + data.reason + ")";
    }
  }
  {
    Statement trial(c,
                    "SELECT session_id, status, ended_at IS NOT NULL, set_number, trial_number, "
                    "attempt FROM trials WHERE trial_id = ?");
    trial.Bind(1, data.trial_id);
    const std::string name =
        "recovery file " + file.string() + " is for trial " + std::to_string(data.trial_id);
    if (!trial.Step()) return name + ", which this database does not have; it is kept";
    session_id = trial.Int(0);
    status = trial.Text(1);
    has_end = trial.Int(2) != 0;
    auto key = [](std::int64_t session, std::int64_t set, std::int64_t t, std::int64_t a) {
      return "(session " + std::to_string(session) + ", set " + std::to_string(set) + ", trial " +
             std::to_string(t) + ", attempt " + std::to_string(a) + ")";
    };
    const std::string ours = key(session_id, trial.Int(3), trial.Int(4), trial.Int(5));
    const std::string theirs =
        key(data.session_id, data.set_number, data.trial_number, data.attempt);
    if (data.session_id != 0 && ours != theirs) {
      return name + " " + theirs + ", but this database's trial " + std::to_string(data.trial_id) +
             " is " + ours + "; it is kept";
    }
  }
  // Filter samples are identified by their seq: those already stored are skipped.
  std::set<std::int64_t> stored;
  if (!data.samples.empty()) {
    Statement select(c, "SELECT seq FROM samples WHERE trial_id = ?1 AND seq BETWEEN ?2 AND ?3");
    select.Bind(1, data.trial_id)
        .Bind(2, data.first_seq)
        .Bind(3, data.first_seq + static_cast<std::int64_t>(data.samples.size()) - 1);
    while (select.Step()) stored.insert(select.Int(0));
  }
  for (std::size_t i = 0; i < data.samples.size(); ++i) {
    const std::int64_t seq = data.first_seq + static_cast<std::int64_t>(i);
    if (stored.count(seq) != 0) {
      ++counts.samples_skipped;
      continue;
    }
    store.InsertSample(data.trial_id, seq, data.samples[i]);
    ++counts.samples_added;
  }
  // Device samples are identified by their position in the trial's stream: the first
  // `stored_count` positions are in the database already.
  std::int64_t stored_count = 0;
  std::int64_t next_chunk = 0;
  {
    Statement select(c,
                     "SELECT coalesce(sum(count), 0), coalesce(max(chunk) + 1, 0) "
                     "FROM device_samples WHERE trial_id = ?");
    select.Bind(1, data.trial_id);
    select.Step();
    stored_count = select.Int(0);
    next_chunk = select.Int(1);
  }
  const auto total = static_cast<std::int64_t>(data.device_samples.size());
  const std::int64_t skip =
      std::clamp<std::int64_t>(stored_count - data.first_device_index, 0, total);
  counts.device_skipped = skip;
  std::span<const DeviceSample> fresh =
      std::span(data.device_samples).subspan(static_cast<std::size_t>(skip));
  while (!fresh.empty()) {
    const std::size_t n = std::min(fresh.size(), kImportDeviceChunk);
    store.InsertDeviceChunk(data.trial_id, next_chunk++,
                            EncodeDeviceChunk(fresh.first(n), data.device_encoding));
    counts.device_added += static_cast<std::int64_t>(n);
    fresh = fresh.subspan(n);
  }
  nlohmann::json details = {{"file", file.string()},
                            {"samples_in_file", data.samples.size()},
                            {"samples_added", counts.samples_added},
                            {"device_samples_in_file", data.device_samples.size()},
                            {"device_samples_added", counts.device_added},
                            {"first_seq", data.first_seq},
                            {"first_device_index", data.first_device_index},
                            {"written_because", data.reason}};
  if (!row_note.empty()) details["trial_row"] = "inserted from the file";
  if (data.first_device_index > stored_count && total > 0) {
    details["device_gap"] = data.first_device_index - stored_count;
  }
  if (data.outcome) {
    std::string not_applied;
    try {
      counts.outcome_applied = store.FinishRecovered(
          data.trial_id, *data.outcome, data.samples_dropped, data.device_samples_dropped);
      if (!counts.outcome_applied) {
        not_applied = "the trial is " + status + (has_end ? " with an end time" : "");
      }
    } catch (const std::invalid_argument& e) {
      not_applied = e.what();
    }
    details["outcome"] = counts.outcome_applied ? "applied" : "not applied: " + not_applied;
    // Never lost: an end that is not applied stays readable in the audit log.
    if (!counts.outcome_applied) details["outcome_json"] = OutcomeJson(*data.outcome);
  }
  AuditEvent event;
  event.who = "hsc recovery";
  event.what = "samples recovered";
  event.why = "recovered " + std::to_string(counts.samples_added + counts.device_added) +
              " samples of trial " + std::to_string(data.trial_id) + row_note + " from " +
              file.string() + (counts.outcome_applied ? ", and the trial's end" : "");
  event.session_id = session_id;
  event.trial_id = data.trial_id;
  event.details_json = details.dump();
  AppendEvent(c, event);
  transaction.Commit();
  return {};
}

}  // namespace

fs::path RecoveryDirectory(const fs::path& database) {
  return fs::path(database.string() + ".recovery");
}

std::vector<std::uint8_t> EncodeRecoveryFile(const RecoveryData& data) {
  nlohmann::json meta = {{"trial_id", data.trial_id},
                         {"reason", data.reason},
                         {"written_at", base::FormatUtc(base::NowUtc())}};
  if (data.session_id != 0) {
    meta["trial"] = {{"session_id", data.session_id},
                     {"set_number", data.set_number},
                     {"trial_number", data.trial_number},
                     {"attempt", data.attempt}};
  }
  if (data.row) {
    meta["trial"] = {{"session_id", data.row->session_id},
                     {"set_number", data.row->set_number},
                     {"trial_number", data.row->trial_number},
                     {"attempt", data.row->attempt}};
    meta["row"] = {{"assistance", data.row->assistance},
                   {"shadow_criterion", data.row->shadow_criterion},
                   {"parameters_json", data.row->parameters_json},
                   {"started_at", base::FormatUtc(data.row->started_at)}};
  }
  if (data.outcome) {
    meta["outcome"] = OutcomeJson(*data.outcome);
    meta["samples_dropped"] = data.samples_dropped;
    meta["device_samples_dropped"] = data.device_samples_dropped;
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
  for (const DeviceSample& d : data.device_samples) PutDeviceSample(w, d);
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
  if (version != kVersion) {
    fail("has format version " + std::to_string(version) + "; this program reads version " +
         std::to_string(kVersion));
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
      const auto& trial = meta.at("trial");
      data.session_id = trial.at("session_id").get<std::int64_t>();
      data.set_number = trial.at("set_number").get<int>();
      data.trial_number = trial.at("trial_number").get<int>();
      data.attempt = trial.at("attempt").get<int>();
    }
    if (meta.contains("row")) {
      const auto& row = meta.at("row");
      TrialRecord& t = data.row.emplace();
      t.session_id = data.session_id;
      t.set_number = data.set_number;
      t.trial_number = data.trial_number;
      t.attempt = data.attempt;
      t.assistance = row.at("assistance").get<std::string>();
      t.shadow_criterion = row.at("shadow_criterion").get<std::string>();
      t.parameters_json = row.at("parameters_json").get<std::string>();
      t.started_at = base::ParseUtc(row.at("started_at").get<std::string>());
    }
    if (data.trial_id == 0 && !data.row) fail("names no trial and carries no trial row");
    if ((flags & kHasOutcome) != 0) {
      data.outcome = OutcomeFromJson(meta.at("outcome"));
      data.samples_dropped = meta.value("samples_dropped", std::int64_t{0});
      data.device_samples_dropped = meta.value("device_samples_dropped", std::int64_t{0});
    }
  } catch (const nlohmann::json::exception& e) {
    fail(std::string("has metadata that is not as expected: ") + e.what());
  } catch (const std::invalid_argument& e) {
    fail(std::string("has metadata that is not as expected: ") + e.what());
  }
  data.samples.resize(static_cast<std::size_t>(samples));
  for (SampleRecord& s : data.samples) s = GetSample(r);
  data.device_samples.resize(static_cast<std::size_t>(device));
  for (DeviceSample& d : data.device_samples) d = GetDeviceSample(r);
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

RecoveryFilesReport ImportRecoveryFiles(Connection& connection, const fs::path& database) {
  RecoveryFilesReport report;
  const fs::path directory = RecoveryDirectory(database);
  std::error_code error;
  if (!fs::exists(directory, error)) return report;
  if (!fs::is_directory(directory, error)) {
    report.problems.push_back("recovery path " + directory.string() +
                              " is not a directory; nothing was imported from it");
    return report;
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(directory, error)) {
    const std::string name = entry.path().filename().string();
    // A `.tmp` is a file whose writer stopped before the rename: imported when it checks out.
    if (entry.is_regular_file() && (EndsWith(name, kExtension) || EndsWith(name, kTempExtension))) {
      files.push_back(entry.path());
    }
  }
  if (error) {
    report.problems.push_back("cannot list the recovery directory " + directory.string() + ": " +
                              error.message());
  }
  std::sort(files.begin(), files.end(),
            [](const fs::path& a, const fs::path& b) { return SortKey(a) < SortKey(b); });
  TrialStore store(connection);
  for (const fs::path& file : files) {
    RecoveryData data;
    try {
      data = ReadRecoveryFile(file);
    } catch (const RecoveryFileError& e) {
      std::string message = e.what();
      try {
        const fs::path aside = SetAside(file);
        report.set_aside.push_back(aside);
        message += "; it was not imported and is kept as " + aside.string();
      } catch (const std::exception& rename_error) {
        report.kept.push_back(file);
        message += "; it was not imported, and could not be renamed aside (" +
                   std::string(rename_error.what()) + ")";
      }
      report.problems.push_back(message);
      try {
        AuditEvent event;
        event.who = "hsc recovery";
        event.what = "recovery file refused";
        event.why = message;
        AppendEvent(connection, event);
      } catch (const std::exception&) {
        // A full disk: the report still says it.
      }
      continue;
    } catch (const std::exception& e) {
      report.kept.push_back(file);
      report.problems.push_back(std::string(e.what()) + "; it is kept for the next open");
      continue;
    }
    ImportCounts counts;
    try {
      const std::string refused = ImportOne(connection, store, file, data, counts);
      if (!refused.empty()) {
        report.kept.push_back(file);
        report.problems.push_back(refused);
        continue;
      }
    } catch (const std::exception& e) {
      // A full disk (or another refusal): rolled back, the file stays for the next open.
      report.kept.push_back(file);
      report.problems.push_back("recovery file " + file.string() + " could not be imported (" +
                                e.what() + "); it is kept and tried again at the next open");
      continue;
    }
    report.imported.push_back({file, data.trial_id, counts.samples_added, counts.device_added,
                               counts.samples_skipped, counts.device_skipped,
                               counts.outcome_applied});
    // Committed: the file has done its job. Should removing it fail, the next open imports it
    // again and finds every sample stored already.
    if (!fs::remove(file, error) || error) {
      report.problems.push_back("recovery file " + file.string() +
                                " was imported but could not be deleted: " + error.message());
    }
  }
  try {
    SyncDirectory(directory);
  } catch (const StorageError& e) {
    report.problems.push_back(e.what());
  }
  if (fs::is_empty(directory, error)) fs::remove(directory, error);
  return report;
}

}  // namespace hsc::storage
