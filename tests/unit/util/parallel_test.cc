#include "util/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <vector>

namespace eogs::util {
namespace {

TEST(ParallelFor, CoversEveryIndexExactlyOnce) {
  std::vector<std::atomic<int>> hits(1003);
  ParallelFor(hits.size(), 17, [&](std::size_t b, std::size_t e) {
    ASSERT_LE(e - b, 17u);
    for (std::size_t i = b; i < e; ++i) hits[i]++;
  });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
}

TEST(ParallelFor, ChunkedSumIsDeterministic) {
  std::vector<double> values(10000);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 1.0 / (1.0 + i);
  auto sum = [&] {
    const std::size_t grain = 97;
    std::vector<double> partial(NumChunks(values.size(), grain), 0.0);
    ParallelForChunks(partial.size(), [&](std::size_t c) {
      const std::size_t b = c * grain, e = std::min(values.size(), b + grain);
      for (std::size_t i = b; i < e; ++i) partial[c] += values[i];
    });
    return std::accumulate(partial.begin(), partial.end(), 0.0);
  };
  const double first = sum();
  for (int k = 0; k < 5; ++k) EXPECT_EQ(sum(), first);
}

TEST(ParallelInvoke, RunsBothCallsBeforeReturning) {
  std::atomic<int> a{0}, b{0};
  ParallelInvoke(
      [&] { ParallelFor(100, 7, [&](std::size_t lo, std::size_t hi) { a += int(hi - lo); }); },
      [&] { b = 1; });
  EXPECT_EQ(a.load(), 100);
  EXPECT_EQ(b.load(), 1);
}

TEST(ThreadLimit, LimitsParallelism) {
  ThreadLimit limit(1);
  EXPECT_EQ(MaxThreads(), 1);
}

}  // namespace
}  // namespace eogs::util
