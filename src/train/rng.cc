#include "train/rng.h"

#include "util/error.h"

#include <cmath>
#include <numbers>
#include <sstream>

namespace eogs::train {

std::uint64_t Rng::UniformIndex(std::uint64_t n) {
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t r = engine_();
  while (r >= limit) r = engine_();
  return r % n;
}

double Rng::Normal() {
  const double u1 = 1.0 - Uniform();  // (0, 1], so the log is finite
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::string Rng::SaveState() const {
  std::ostringstream out;
  out << engine_;
  return out.str();
}

void Rng::LoadState(const std::string& state) {
  std::istringstream in(state);
  std::mt19937_64 engine;
  in >> engine;
  if (in.fail()) throw InputError("train: checkpoint holds a malformed random-number state");
  engine_ = engine;
}

}  // namespace eogs::train
