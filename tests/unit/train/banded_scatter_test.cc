#include "train/banded_scatter.h"

#include "util/parallel.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace eogs::train {
namespace {

// Source rows y scatter random values to target rows y + shift(x, y), shift in [0, spread]:
// band spans overlap their neighbours, so the scatter needs several phases.
struct Case {
  int rows = 97, cols = 31, spread = 0;
  std::vector<float> values;
  std::vector<int> shifts;
  Case(int spread_rows, std::uint32_t seed) : spread(spread_rows) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> value(-1.0f, 1.0f);
    std::uniform_int_distribution<int> shift(0, spread);
    for (int i = 0; i < rows * cols; ++i) {
      values.push_back(value(rng));
      shifts.push_back(shift(rng));
    }
  }
  int target_rows() const { return rows + spread; }
  void ScatterRow(int y, std::vector<float>* target) const {
    for (int x = 0; x < cols; ++x) {
      const int i = y * cols + x;
      (*target)[(y + shifts[i]) * cols + x] += values[i];
    }
  }
  std::vector<float> Banded(int threads, int* calls) const {
    util::ThreadLimit limit(threads);
    std::vector<float> target(static_cast<std::size_t>(target_rows()) * cols, 0.0f);
    *calls = 0;
    BandedParallelScatter(
        rows,
        [&](int y) {
          return std::pair<int, int>{y, y + spread};
        },
        [&](int y0, int y1) {
          ++*calls;  // one call per band, never concurrently on one band
          for (int y = y0; y < y1; ++y) ScatterRow(y, &target);
        });
    return target;
  }
};

TEST(BandedParallelScatter, SameSumsAsSerialAndIdenticalBytesForAnyThreadCount) {
  for (const int spread : {0, 5, 20, 200}) {
    SCOPED_TRACE(spread);
    const Case c(spread, 7 + spread);
    std::vector<float> serial(static_cast<std::size_t>(c.target_rows()) * c.cols, 0.0f);
    for (int y = 0; y < c.rows; ++y) c.ScatterRow(y, &serial);
    int calls1 = 0, calls2 = 0, calls4 = 0;
    const std::vector<float> one = c.Banded(1, &calls1);
    const std::vector<float> two = c.Banded(2, &calls2);
    const std::vector<float> four = c.Banded(4, &calls4);
    EXPECT_EQ(calls1, 8);  // 8 bands, each scattered once
    EXPECT_EQ(calls2, 8);
    for (std::size_t i = 0; i < serial.size(); ++i) EXPECT_NEAR(one[i], serial[i], 1e-5) << i;
    EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(one.data(), four.data(), one.size() * sizeof(float)));
  }
}

TEST(BandedParallelScatter, FewRowsAndEmptySpans) {
  int calls = 0;
  BandedParallelScatter(
      3,
      [](int) {
        return std::pair<int, int>{INT_MAX, INT_MIN};
      },
      [&](int y0, int y1) {
        EXPECT_EQ(y1 - y0, 1);
        ++calls;
      });
  EXPECT_EQ(calls, 3);
  BandedParallelScatter(
      0,
      [](int) {
        return std::pair<int, int>{0, 0};
      },
      [&](int, int) { ADD_FAILURE() << "no rows, no call"; });
}

}  // namespace
}  // namespace eogs::train
