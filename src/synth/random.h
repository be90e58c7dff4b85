// Deterministic random numbers for the synthetic scene: SplitMix64 streams and hash noise whose
// values depend only on the seed and the arguments (never on the standard library's
// distributions, whose output is implementation-defined, nor on thread scheduling).
#pragma once

#include <cmath>
#include <cstdint>

namespace eogs::synth {

// SplitMix64 finaliser: a well-mixed 64-bit hash of x.
inline std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline std::uint64_t HashCombine(std::uint64_t a, std::uint64_t b) { return Mix64(a ^ Mix64(b)); }

// A sequential stream seeded by a 64-bit value.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(Mix64(seed)) {}
  std::uint64_t Next() {
    state_ += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi].
  int Int(int lo, int hi) {
    return lo + static_cast<int>(Uniform() * (hi - lo + 1) - 1e-12 * (hi - lo + 1));
  }
  // Standard normal (Box-Muller, one value per call).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

// Uniform in [0, 1) from a hash of (seed, i, j).
inline double HashUniform(std::uint64_t seed, std::int64_t i, std::int64_t j) {
  const std::uint64_t h =
      HashCombine(HashCombine(seed, static_cast<std::uint64_t>(i)), static_cast<std::uint64_t>(j));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// Smooth value noise in [-1, 1] at (x, y) with lattice spacing `period` (same unit as x, y).
inline double ValueNoise(std::uint64_t seed, double x, double y, double period) {
  const double u = x / period, v = y / period;
  const double fu = std::floor(u), fv = std::floor(v);
  const auto i = static_cast<std::int64_t>(fu), j = static_cast<std::int64_t>(fv);
  double tu = u - fu, tv = v - fv;
  tu = tu * tu * (3 - 2 * tu);
  tv = tv * tv * (3 - 2 * tv);
  const double a = HashUniform(seed, i, j), b = HashUniform(seed, i + 1, j);
  const double c = HashUniform(seed, i, j + 1), d = HashUniform(seed, i + 1, j + 1);
  return 2.0 * ((a * (1 - tu) + b * tu) * (1 - tv) + (c * (1 - tu) + d * tu) * tv) - 1.0;
}

}  // namespace eogs::synth
