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
    if (f.optional_since > 0) continue;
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
  // A value that became optional after format 1: its bit, after format 1's, says it is absent,
  // so the bit a format-1 file leaves 0 reads as present.
  for (const auto& f : kSampleFields) {
    if (f.optional_since == 0) continue;
    VisitField(f, s, [&](const auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, std::optional<double>>) put(!v.has_value());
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
    if (kSampleFields[i].optional_since > 0) continue;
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
  for (std::size_t i = 0; i < kSampleFields.size(); ++i) {
    if (kSampleFields[i].optional_since == 0) continue;
    VisitField(kSampleFields[i], s, [&](auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, std::optional<double>>) {
        if (!get()) v = optional_values[i];
      }
    });
  }
  return s;
}

void PutDeviceSample(Writer& w, const core::DeviceSample& d) {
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

core::DeviceSample GetDeviceSample(Reader& r) {
  core::DeviceSample d;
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
static_assert(OnlyTypes<core::DeviceSample, kDeviceSampleFields.size(), double, float,
                        std::uint32_t>(kDeviceSampleFields));

template <typename T>
struct IsOptionalValue : std::false_type {};
template <typename T>
struct IsOptionalValue<std::optional<T>> : std::true_type {};

}  // namespace

nlohmann::json TrialFieldsJson(std::span<const Field<TrialRecord>> fields, const TrialRecord& t) {
  nlohmann::json j = nlohmann::json::object();
  for (const Field<TrialRecord>& f : fields) {
    nlohmann::json& out = j[std::string(f.name)];
    VisitField(f, t, [&](const auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, UtcTime>) {
        out = base::FormatUtc(v);
      } else if constexpr (std::is_same_v<T, std::optional<UtcTime>>) {
        out = v ? nlohmann::json(base::FormatUtc(*v)) : nlohmann::json(nullptr);
      } else if constexpr (std::is_same_v<T, core::TrialStatus>) {
        out = std::string(ToString(v));
      } else if constexpr (IsOptionalValue<T>::value) {
        out = v ? nlohmann::json(*v) : nlohmann::json(nullptr);
      } else {
        out = v;
      }
    });
  }
  return j;
}

void TrialFieldsFromJson(std::span<const Field<TrialRecord>> fields, const nlohmann::json& j,
                         TrialRecord& t) {
  ClearOptionalParts(fields, t);
  auto is_null = [&](std::size_t i) {
    const auto it = j.find(std::string(fields[i].name));
    return it == j.end() || it->is_null();
  };
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const Field<TrialRecord>& f = fields[i];
    const std::string name(f.name);
    if (f.since > kFormat1Schema && !j.contains(name)) continue;
    const nlohmann::json& in = j.at(name);
    VisitField(f, t, [&](auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, UtcTime>) {
        v = base::ParseUtc(in.get<std::string>());
      } else if constexpr (std::is_same_v<T, std::optional<UtcTime>>) {
        v.reset();
        if (!in.is_null()) v = base::ParseUtc(in.get<std::string>());
      } else if constexpr (std::is_same_v<T, core::TrialStatus>) {
        v = core::ParseTrialStatus(in.get<std::string>());
      } else if constexpr (IsOptionalPartSlot<T>::value) {
        if (!in.is_null()) v.Set(in.get<double>(), f.name);
      } else if constexpr (IsOptionalValue<T>::value) {
        v.reset();
        if (!in.is_null()) v = in.get<typename T::value_type>();
      } else {
        v = in.get<T>();
      }
    });
  }
  CheckOptionalParts(fields, t, is_null);
}

nlohmann::json OutcomeJson(const TrialOutcome& o) {
  TrialRecord end;
  end.metrics = o.metrics;
  end.timing = o.timing;
  return {{"status", std::string(ToString(o.status))},
          {"reason", o.reason},
          {"ended_at", base::FormatUtc(o.ended_at == UtcTime{} ? base::NowUtc() : o.ended_at)},
          {"metrics", TrialFieldsJson(kTrialMetrics, end)},
          {"timing", TrialFieldsJson(kTrialTiming, end)},
          {"actor", {{"who", o.actor.who}, {"why", o.actor.why}}}};
}

TrialOutcome OutcomeFromJson(const nlohmann::json& j) {
  TrialOutcome o;
  o.status = core::ParseTrialStatus(j.at("status").get<std::string>());
  o.reason = j.at("reason").get<std::string>();
  o.ended_at = base::ParseUtc(j.at("ended_at").get<std::string>());
  TrialRecord end;
  TrialFieldsFromJson(kTrialMetrics, j.at("metrics"), end);
  TrialFieldsFromJson(kTrialTiming, j.at("timing"), end);
  o.metrics = end.metrics;
  o.timing = end.timing;
  o.actor.who = j.at("actor").at("who").get<std::string>();
  o.actor.why = j.at("actor").at("why").get<std::string>();
  return o;
}

}  // namespace hsc::storage::detail
