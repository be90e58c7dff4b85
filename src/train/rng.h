// Deterministic random numbers for training: a 64-bit Mersenne Twister with our own conversions
// to uniform and normal variates (the standard library's distributions are implementation
// defined), so a seed gives the same sequence on every platform. The state serialises to text,
// which is what checkpoints store.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace eogs::train {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1337) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n >= 1 (rejection sampling, no modulo bias).
  std::uint64_t UniformIndex(std::uint64_t n);
  // Standard normal N(0, 1) by the Box–Muller transform (one variate per call, two uniforms).
  double Normal();

  std::string SaveState() const;
  // Throws InputError when `state` is not a state written by SaveState.
  void LoadState(const std::string& state);

 private:
  std::mt19937_64 engine_;
};

}  // namespace eogs::train
