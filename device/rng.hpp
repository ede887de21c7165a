#pragma once

// A small, seeded, platform-independent random source (xoshiro256** seeded by splitmix64,
// normals by Marsaglia's polar method, two from each accepted pair of uniforms). Its whole state
// lives in the object, so two devices built with the same seeds produce bit-identical samples;
// std::normal_distribution is avoided because its algorithm differs between standard libraries.
// Real-time safe.

#include <cmath>
#include <cstdint>

namespace hsc::device {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& word : state_) {
      seed += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      word = z ^ (z >> 31);
    }
  }

  /// 64 random bits.
  std::uint64_t NextU64() {
    const std::uint64_t result = Rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

  /// Standard normal by Marsaglia's polar method: a point (v1, v2) uniform in the unit disc
  /// (pairs outside it redrawn) gives two independent normals v·√(−2 ln s / s), s = v1² + v2².
  /// The first is returned, the second kept for the next call: one logarithm and one square root
  /// for two normals, and no trigonometry (Box–Muller's cosine took most of a normal's time).
  double Normal() {
    if (spare_ == Spare::kValue) {
      spare_ = Spare::kNone;
      return spare_value_;
    }
    if (spare_ == Spare::kPending) {
      spare_ = Spare::kNone;
      return pending_v_ * PolarScale(pending_s_);
    }
    double v1, v2, s;
    DrawPolarPoint(&v1, &v2, &s);
    const double scale = PolarScale(s);
    spare_value_ = v2 * scale;
    spare_ = Spare::kValue;
    return v1 * scale;
  }

  /// Advances the state exactly as Normal() does, without computing the value: for a draw
  /// that is multiplied by zero, so that the draws after it stay the same. A skipped first
  /// normal of a pair keeps the pair's point, and its second is computed only if it is drawn.
  void SkipNormal() {
    if (spare_ != Spare::kNone) {
      spare_ = Spare::kNone;
      return;
    }
    double v1;
    DrawPolarPoint(&v1, &pending_v_, &pending_s_);
    spare_ = Spare::kPending;
  }

 private:
  // What the second normal of the last pair is: none, computed, or its point kept uncomputed.
  enum class Spare : std::uint8_t { kNone, kValue, kPending };

  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  // A point uniform in the open unit disc without its centre; s = v1² + v2² in (0, 1). A pair
  // outside is redrawn with probability 1 − π/4: 1.27 pairs on average, ten in a row once in
  // about 5·10⁶ points, and no call can block.
  void DrawPolarPoint(double* v1, double* v2, double* s) {
    do {
      *v1 = 2.0 * Uniform() - 1.0;
      *v2 = 2.0 * Uniform() - 1.0;
      *s = *v1 * *v1 + *v2 * *v2;
    } while (!(*s < 1.0) || *s == 0.0);
  }

  static double PolarScale(double s) { return std::sqrt(-2.0 * std::log(s) / s); }

  std::uint64_t state_[4]{};
  Spare spare_ = Spare::kNone;
  double spare_value_ = 0.0;
  double pending_v_ = 0.0;
  double pending_s_ = 0.0;
};

}  // namespace hsc::device
