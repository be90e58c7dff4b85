// The one wrapper around oneTBB. Work is split into fixed chunks whose boundaries depend only on
// the range and the grain, never on scheduling, so per-chunk results combined in chunk order are
// deterministic for a given input.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace eogs::util {

// Limits the number of worker threads while alive (0 = all hardware threads). Create one near
// the top of a command; nested limits keep the smallest.
class ThreadLimit {
 public:
  explicit ThreadLimit(int num_threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Number of threads parallel work may use now.
int MaxThreads();

// Calls body(begin, end) on disjoint chunks [begin, end) covering [0, n), each at most `grain`
// long (grain >= 1), possibly concurrently.
void ParallelFor(std::size_t n,
                 std::size_t grain,
                 const std::function<void(std::size_t begin, std::size_t end)>& body);

// Number of chunks ParallelFor(n, grain, ...) makes; chunk k is
// [k*grain, min(n, (k+1)*grain)). Lets callers keep per-chunk accumulators.
inline std::size_t NumChunks(std::size_t n, std::size_t grain) {
  return grain == 0 ? 0 : (n + grain - 1) / grain;
}

// Calls body(chunk_index) for chunk_index in [0, num_chunks), possibly concurrently.
void ParallelForChunks(std::size_t num_chunks, const std::function<void(std::size_t chunk)>& body);

// Calls a() and b(), possibly concurrently, and returns when both have returned. Each may use
// ParallelFor inside; their results must not depend on which thread runs them.
void ParallelInvoke(const std::function<void()>& a, const std::function<void()>& b);

}  // namespace eogs::util
