#pragma once
/// \file
/// Deterministic pseudo-random numbers: the same seed gives the same sequence on every
/// platform (xoshiro256** seeded through splitmix64; Gaussian by Box–Muller).
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string_view>

namespace exo {

class Rng {
 public:
  /// Real-time safe.
  explicit Rng(uint64_t seed = 0) noexcept { reseed(seed); }

  /// Restarts the sequence from a seed. Real-time safe.
  void reseed(uint64_t seed) noexcept {
    uint64_t x = seed;
    for (auto& word : s_) word = splitmix64(&x);
    has_spare_ = false;
  }

  /// Next 64 random bits. Real-time safe.
  uint64_t next() noexcept {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1). Real-time safe.
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi). Real-time safe.
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }

  /// Standard normal (mean 0, standard deviation 1). Real-time safe.
  double gaussian() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * std::numbers::pi * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

  /// A seed for an independent sub-stream (e.g. one per arm or per sensor).
  static uint64_t derive(uint64_t seed, uint64_t stream) noexcept {
    uint64_t x = seed ^ (0x9E3779B97F4A7C15ull * (stream + 1));
    return splitmix64(&x);
  }
  /// A seed for the sub-stream a name selects (e.g. a subject id), through its 64-bit
  /// FNV-1a hash: the same on every platform.
  static uint64_t derive(uint64_t seed, std::string_view name) noexcept {
    uint64_t hash = 0xcbf29ce484222325ull;
    for (unsigned char byte : name) hash = (hash ^ byte) * 0x100000001b3ull;
    return derive(seed, hash);
  }

 private:
  static uint64_t rotl(uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  static uint64_t splitmix64(uint64_t* x) noexcept {
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace exo
