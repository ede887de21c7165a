#include "hsc/storage/detail/recovery_codec.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <type_traits>

#include "hsc/base/utc_time.hpp"

namespace hsc::storage::detail {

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

namespace {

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

}  // namespace

nlohmann::json OutcomeJson(const TrialOutcome& o) {
  return {{"status", std::string(ToString(o.status))},
          {"reason", o.reason},
          {"ended_at", base::FormatUtc(o.ended_at == UtcTime{} ? base::NowUtc() : o.ended_at)},
          {"metrics", PartJson(kTrialMetricsFields, o.metrics)},
          {"timing", PartJson(kTimingQcFields, o.timing)},
          {"actor", {{"who", o.actor.who}, {"why", o.actor.why}}}};
}

TrialOutcome OutcomeFromJson(const nlohmann::json& j) {
  TrialOutcome o;
  o.status = core::ParseTrialStatus(j.at("status").get<std::string>());
  o.reason = j.at("reason").get<std::string>();
  o.ended_at = base::ParseUtc(j.at("ended_at").get<std::string>());
  PartFromJson(kTrialMetricsFields, j.at("metrics"), o.metrics);
  PartFromJson(kTimingQcFields, j.at("timing"), o.timing);
  o.actor.who = j.at("actor").at("who").get<std::string>();
  o.actor.why = j.at("actor").at("why").get<std::string>();
  return o;
}

}  // namespace hsc::storage::detail
