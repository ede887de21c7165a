#pragma once

// A small, seeded, platform-independent random source (xoshiro256** seeded by splitmix64,
// Box–Muller normals). Its whole state lives in the object, so two devices built with the
// same seeds produce bit-identical samples; std::normal_distribution is avoided because its
// algorithm differs between standard libraries. Real-time safe.

#include <cmath>
#include <cstdint>
#include <numbers>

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

  /// Standard normal (Box–Muller; one value per call, no cached pair).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]: log is finite
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

  /// Advances the state exactly as Normal() does, without computing the value: for a draw
  /// that is multiplied by zero, so that the draws after it stay the same.
  void SkipNormal() {
    NextU64();
    NextU64();
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t state_[4]{};
};

}  // namespace hsc::device
