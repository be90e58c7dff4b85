// Deterministic parallel sums for the training code: work is cut into fixed chunks
// (util::ParallelFor) and the per-chunk partial sums are added in chunk order, so the result
// does not depend on the thread count or on scheduling.
#pragma once

#include "util/parallel.h"

#include <array>
#include <cstddef>
#include <vector>

namespace eogs::train {

// Sum over chunks of body(begin, end) -> std::array<double, K>, added in chunk order.
template <std::size_t K, typename Body>
std::array<double, K> DeterministicSum(std::size_t n, std::size_t grain, const Body& body) {
  const std::size_t num_chunks = util::NumChunks(n, grain);
  std::vector<std::array<double, K>> partial(num_chunks);
  util::ParallelFor(n, grain, [&](std::size_t begin, std::size_t end) {
    partial[begin / grain] = body(begin, end);
  });
  std::array<double, K> total{};
  for (const auto& p : partial)
    for (std::size_t k = 0; k < K; ++k) total[k] += p[k];
  return total;
}

// Σ values[0, n) in double with 4 interleaved partial sums, added in a fixed order at the end:
// deterministic, and vectorisable (a per-element `double acc += x` chain keeps the loop that
// produces x scalar; write x to a buffer and sum it with this instead). T: float or double.
template <typename T>
double SumAsDouble(const T* values, std::size_t n) {
  double lanes[4] = {0, 0, 0, 0};
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (int k = 0; k < 4; ++k) lanes[k] += values[i + k];
  for (; i < n; ++i) lanes[i % 4] += values[i];
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
}

}  // namespace eogs::train
