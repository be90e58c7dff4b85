// eval/registration: NaN-aware downsampling and NCC, multiscale shift search (convention, large
// shifts, bounds, NaN holes, flat input) and the vertical offset, on small synthetic DSMs.
#include "eval/registration.h"

#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace eogs::eval {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A city-like DSM: gentle terrain plus random box "buildings" (seeded).
util::ImageF SyntheticDsm(int height, int width, unsigned seed = 7) {
  util::ImageF dsm(1, height, width);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      dsm.at(0, y, x) = static_cast<float>(3.0 * std::sin(x / 17.0) + 2.0 * std::cos(y / 23.0));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pos_x(0, width - 1), pos_y(0, height - 1), size(3, 14);
  std::uniform_real_distribution<float> tall(3.0f, 25.0f);
  for (int b = 0; b < height * width / 150; ++b) {
    const int x0 = pos_x(rng), y0 = pos_y(rng), w = size(rng), h = size(rng);
    const float z = tall(rng);
    for (int y = y0; y < std::min(height, y0 + h); ++y)
      for (int x = x0; x < std::min(width, x0 + w); ++x) dsm.at(0, y, x) += z;
  }
  return dsm;
}

// Content displaced by (dx, dy): out(r, c) = in(r − dy, c − dx), NaN outside.
util::ImageF Displace(const util::ImageF& in, int dx, int dy) {
  return ApplyShift(in, PixelShift{-dx, -dy});
}

TEST(Downsample2xNanMean, AveragesFiniteValuesAndKeepsOddEdges) {
  util::ImageF in(1, 3, 3);
  const float v[9] = {1, 2, 10, 3, kNaN, 20, 5, 7, kNaN};
  for (int i = 0; i < 9; ++i) in.data()[i] = v[i];
  const util::ImageF out = Downsample2xNanMean(in);
  ASSERT_EQ(out.height(), 2);
  ASSERT_EQ(out.width(), 2);
  EXPECT_FLOAT_EQ(out.at(0, 0, 0), 2.0f);   // (1 + 2 + 3) / 3, NaN skipped
  EXPECT_FLOAT_EQ(out.at(0, 0, 1), 15.0f);  // (10 + 20) / 2
  EXPECT_FLOAT_EQ(out.at(0, 1, 0), 6.0f);   // (5 + 7) / 2
  EXPECT_TRUE(std::isnan(out.at(0, 1, 1)));
}

TEST(NanAwareNcc, IsOneForAnAffineCopyAndIgnoresNaN) {
  const util::ImageF truth = SyntheticDsm(60, 50);
  util::ImageF pred = truth;
  for (float& v : pred.data()) v = 2.0f * v + 5.0f;
  pred.at(0, 10, 10) = kNaN;
  EXPECT_NEAR(NanAwareNcc(truth, pred, {}), 1.0, 1e-9);
  EXPECT_LT(NanAwareNcc(truth, pred, {3, 0}), 0.99);
}

TEST(NanAwareNcc, UndefinedForFlatInput) {
  const util::ImageF truth = SyntheticDsm(30, 30);
  const util::ImageF flat(1, 30, 30, 4.0f);
  EXPECT_TRUE(std::isnan(NanAwareNcc(truth, flat, {})));
}

TEST(FindShiftNcc, ReportsWhereThePredictionContentLies) {
  const util::ImageF truth = SyntheticDsm(80, 90);
  const util::ImageF pred = Displace(truth, 3, -2);  // content 3 columns right, 2 rows up
  const ShiftSearchResult r = FindShiftNcc(truth, pred, {});
  EXPECT_EQ(r.shift.dx, 3);
  EXPECT_EQ(r.shift.dy, -2);
  EXPECT_EQ(r.levels, 0);  // 80 px <= 100: no pyramid
  EXPECT_NEAR(r.ncc, 1.0, 1e-9);
  const util::ImageF registered = ApplyShift(pred, r.shift);
  EXPECT_EQ(registered.at(0, 40, 40), truth.at(0, 40, 40));
}

TEST(FindShiftNcc, MultiscaleFindsShiftsBeyondOneLevelsRadius) {
  const util::ImageF truth = SyntheticDsm(256, 240, 11);
  const util::ImageF pred = Displace(truth, -17, 23);
  const ShiftSearchResult r = FindShiftNcc(truth, pred, {});
  EXPECT_EQ(r.levels, 2);  // 256 -> 128 -> 64
  EXPECT_EQ(r.shift.dx, -17);
  EXPECT_EQ(r.shift.dy, 23);
}

TEST(FindShiftNcc, WithoutPyramidTheSearchStopsAtTheRadius) {
  const util::ImageF truth = SyntheticDsm(256, 240, 11);
  const util::ImageF pred = Displace(truth, -17, 23);
  ShiftSearchOptions options;
  options.min_pyramid_size_px = 1000;  // single level: ±5 only
  const ShiftSearchResult r = FindShiftNcc(truth, pred, options);
  EXPECT_LE(std::abs(r.shift.dx), 5);
  EXPECT_LE(std::abs(r.shift.dy), 5);
}

TEST(FindShiftNcc, MaxShiftBoundsTheResult) {
  const util::ImageF truth = SyntheticDsm(200, 200, 3);
  const util::ImageF pred = Displace(truth, 12, 0);
  ShiftSearchOptions options;
  options.max_shift_px = 4;
  const ShiftSearchResult r = FindShiftNcc(truth, pred, options);
  EXPECT_LE(std::abs(r.shift.dx), 4);
  EXPECT_LE(std::abs(r.shift.dy), 4);
  options.max_shift_px = 0;
  const ShiftSearchResult none = FindShiftNcc(truth, pred, options);
  EXPECT_EQ(none.shift.dx, 0);
  EXPECT_EQ(none.shift.dy, 0);
}

TEST(FindShiftNcc, RobustToNaNHoles) {
  const util::ImageF truth = SyntheticDsm(150, 150, 5);
  util::ImageF pred = Displace(truth, 4, 6);
  for (int y = 20; y < 90; ++y)
    for (int x = 30; x < 70; ++x) pred.at(0, y, x) = kNaN;
  util::ImageF holed_truth = truth;
  for (int y = 100; y < 140; ++y)
    for (int x = 100; x < 140; ++x) holed_truth.at(0, y, x) = kNaN;
  const ShiftSearchResult r = FindShiftNcc(holed_truth, pred, {});
  EXPECT_EQ(r.shift.dx, 4);
  EXPECT_EQ(r.shift.dy, 6);
}

TEST(FindShiftNcc, FlatPredictionKeepsZeroShiftWithUndefinedNcc) {
  const util::ImageF truth = SyntheticDsm(150, 150);
  const util::ImageF flat(1, 150, 150, 1.0f);
  const ShiftSearchResult r = FindShiftNcc(truth, flat, {});
  EXPECT_EQ(r.shift.dx, 0);
  EXPECT_EQ(r.shift.dy, 0);
  EXPECT_TRUE(std::isnan(r.ncc));
}

TEST(FindShiftNcc, OptionsAreChecked) {
  ShiftSearchOptions options;
  options.search_radius_px = 0;
  try {
    options.Check();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("search_radius_px=0"));
  }
}

TEST(MeanVerticalOffset, IsTruthMinusPredictionOverCommonPixels) {
  const util::ImageF truth = SyntheticDsm(40, 40);
  util::ImageF pred = truth;
  for (float& v : pred.data()) v += 1.5f;
  pred.at(0, 0, 0) = 1000.0f;
  util::ImageF holed_truth = truth;
  holed_truth.at(0, 0, 0) = kNaN;  // the outlier is not common
  EXPECT_NEAR(MeanVerticalOffset(holed_truth, pred), -1.5, 1e-5);
}

}  // namespace
}  // namespace eogs::eval
