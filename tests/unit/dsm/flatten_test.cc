// The plyflatten rule of METHOD §7.1 on hand-made points: grid origin and size, the 3 × 3 mean,
// NaN for empty cells, user grids.
#include "dsm/flatten.h"

#include "util/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace eogs::dsm {
namespace {

using P = Eigen::Vector3d;

TEST(GridForPoints, OriginAndSizeFollowPlyflatten) {
  // x in [10.2, 11.9], y in [20.1, 21.3], r = 0.5.
  const std::vector<P> points = {P(10.2, 20.1, 0), P(11.9, 21.3, 0), P(10.7, 20.6, 0)};
  const DsmGrid g = GridForPoints(points, 0.5);
  EXPECT_DOUBLE_EQ(g.x_min_m, 10.0);  // floor(10.2 / 0.5) · 0.5
  EXPECT_EQ(g.width, 4);              // 1 + floor((11.9 − 10) / 0.5)
  EXPECT_DOUBLE_EQ(g.y_max_m, 21.5);  // ceil(21.3 / 0.5) · 0.5
  EXPECT_EQ(g.height, 4);             // 1 − floor((20.1 − 21.5) / 0.5) = 1 − floor(−2.8)
  const auto gt = g.Geotransform();
  EXPECT_DOUBLE_EQ(gt[0], 10.0);
  EXPECT_DOUBLE_EQ(gt[1], 0.5);
  EXPECT_DOUBLE_EQ(gt[3], 21.5);
  EXPECT_DOUBLE_EQ(gt[5], -0.5);
}

TEST(GridForPoints, UtmSizedCoordinatesAndExactMultiples) {
  // A point exactly on a multiple of r: xoff is that point, and one more row appears below an
  // exact y_min (ysize = 1 − floor(−2) = 3 for a 1 m span at 0.5 m).
  const std::vector<P> points = {P(435000.0, 3354001.0, 5), P(435001.0, 3354000.0, 5)};
  const DsmGrid g = GridForPoints(points, 0.5);
  EXPECT_DOUBLE_EQ(g.x_min_m, 435000.0);
  EXPECT_EQ(g.width, 3);
  EXPECT_DOUBLE_EQ(g.y_max_m, 3354001.0);
  EXPECT_EQ(g.height, 3);
}

TEST(GridForPoints, RejectsBadCellAndNoPoints) {
  EXPECT_THROW(GridForPoints({P(0, 0, 0)}, 0.0), ConfigError);
  EXPECT_THROW(GridForPoints({P(0, 0, 0)}, std::nan("")), ConfigError);
  EXPECT_THROW(GridForPoints({}, 0.5), InputError);
}

TEST(FlattenPoints, OnePointFillsItsThreeByThreeBlock) {
  DsmGrid g;
  g.x_min_m = 0;
  g.y_max_m = 5;
  g.cell_size_m = 1;
  g.width = g.height = 5;
  const FlattenResult r = FlattenPoints({P(2.5, 2.5, 7.0)}, g);  // cell (col 2, row 2)
  EXPECT_EQ(r.num_valid_cells, 9);
  EXPECT_EQ(r.num_points_used, 1);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 5; ++x) {
      const float v = r.height_m.at(0, y, x);
      if (std::abs(x - 2) <= 1 && std::abs(y - 2) <= 1) {
        EXPECT_FLOAT_EQ(v, 7.0f) << x << "," << y;
      } else {
        EXPECT_TRUE(std::isnan(v)) << x << "," << y;
      }
    }
  }
}

TEST(FlattenPoints, CellIsTheMeanOfAllContributions) {
  DsmGrid g;
  g.x_min_m = 0;
  g.y_max_m = 4;
  g.cell_size_m = 1;
  g.width = 4;
  g.height = 4;
  // A in cell (1, 1) height 2, B in cell (2, 1) height 6, C in cell (1, 1) too, height 4.
  const FlattenResult r = FlattenPoints({P(1.5, 2.5, 2), P(2.2, 2.9, 6), P(1.1, 2.1, 4)}, g);
  EXPECT_FLOAT_EQ(r.height_m.at(0, 1, 1), 4.0f);    // (2 + 6 + 4) / 3
  EXPECT_FLOAT_EQ(r.height_m.at(0, 0, 0), 3.0f);    // A and C only: (2 + 4) / 2
  EXPECT_FLOAT_EQ(r.height_m.at(0, 2, 3), 6.0f);    // B only
  EXPECT_FLOAT_EQ(r.height_m.at(0, 2, 2), 4.0f);    // A, B, C
  EXPECT_TRUE(std::isnan(r.height_m.at(0, 3, 0)));  // row 3 is two rows below every point
  EXPECT_EQ(r.num_valid_cells, 12);
}

TEST(FlattenPoints, PointsJustOutsideReachTheBorderAndFarOnesAreIgnored) {
  DsmGrid g;
  g.x_min_m = 0;
  g.y_max_m = 2;
  g.cell_size_m = 1;
  g.width = g.height = 2;
  const FlattenResult r = FlattenPoints({P(-0.5, 1.5, 3), P(10, 10, 100), P(1.5, 0.5, NAN)}, g);
  EXPECT_FLOAT_EQ(r.height_m.at(0, 0, 0), 3.0f);  // column −1 spills onto column 0
  EXPECT_FLOAT_EQ(r.height_m.at(0, 1, 0), 3.0f);
  EXPECT_TRUE(std::isnan(r.height_m.at(0, 0, 1)));
  EXPECT_EQ(r.num_points_used, 1);
}

TEST(FlattenPoints, SubGridHoldsTheSameValuesAsTheFullGrid) {
  std::vector<P> points;
  for (int i = 0; i < 200; ++i) {
    points.emplace_back(0.37 * (i % 17), 0.53 * (i / 17), std::sin(0.1 * i));
  }
  const DsmGrid full = GridForPoints(points, 0.5);
  const DsmGrid sub = GridFromBounds(
      full.x_min_m + 1.0, full.y_max_m - 3.0, full.x_min_m + 3.0, full.y_max_m - 1.0, 0.5);
  const FlattenResult a = FlattenPoints(points, full), b = FlattenPoints(points, sub);
  ASSERT_EQ(b.height_m.width(), 4);
  ASSERT_EQ(b.height_m.height(), 4);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      const float va = a.height_m.at(0, y + 2, x + 2), vb = b.height_m.at(0, y, x);
      ASSERT_TRUE(std::isfinite(va));
      EXPECT_FLOAT_EQ(vb, va);
    }
  }
}

TEST(GridFromBounds, GdalwarpTeSemanticsAndBadExtents) {
  const DsmGrid g = GridFromBounds(100.0, 200.0, 110.0, 205.0, 0.5);
  EXPECT_DOUBLE_EQ(g.x_min_m, 100.0);
  EXPECT_DOUBLE_EQ(g.y_max_m, 205.0);
  EXPECT_EQ(g.width, 20);
  EXPECT_EQ(g.height, 10);
  EXPECT_THROW(GridFromBounds(110, 200, 100, 205, 0.5), ConfigError);
  EXPECT_THROW(GridFromBounds(100, 200, 110, 205, -1), ConfigError);
  try {
    GridFromBounds(0, 0, 0.1, 1, 0.5);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--bounds"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace eogs::dsm
