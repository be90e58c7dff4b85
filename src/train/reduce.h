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

}  // namespace eogs::train
