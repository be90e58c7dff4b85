#include "flow/image_shift.h"

#include "test_support.h"

#include "io/raster_io.h"

#include <gdal.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace eogs::flow {
namespace {

// A 320 × 320 window of a JAX_068 view (8-bit RGB / 255), read with GDAL through io, starting
// at (x0, y0) of the file; empty when the data is absent.
util::ImageF JaxWindow(int x0, int y0, int size) {
  const auto dir = test::Jax068Dir();
  if (dir.empty()) return {};
  GDALAllRegister();
  const io::GeoRaster r = io::ReadGeoRaster((dir / "images" / "JAX_068_001_RGB.tif").string());
  util::ImageF out(r.bands(), size, size);
  for (int c = 0; c < r.bands(); ++c)
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) out.at(c, y, x) = r.data.at(c, y0 + y, x0 + x) / 255.0f;
  return out;
}

// A pair of windows that differ by a pure translation: observation(p) = big(p + shift/2) and
// render(p) = big(p − shift/2), so observation(p) = render(p + shift). Both are bilinear
// resamplings of the real image with mirror-image kernels (same blur), and the crop keeps the
// border padding out.
struct ShiftedPair {
  util::ImageF observation, render;
};

ShiftedPair MakePair(double dx, double dy, int size = 320) {
  const int margin = 16;
  const util::ImageF big = JaxWindow(200 - margin, 240 - margin, size + 2 * margin);
  if (big.empty()) return {};
  const util::ImageF obs = ApplyImageShift(big, 0.5 * dx, 0.5 * dy);
  const util::ImageF ren = ApplyImageShift(big, -0.5 * dx, -0.5 * dy);
  ShiftedPair pair{util::ImageF(3, size, size), util::ImageF(3, size, size)};
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        pair.observation.at(c, y, x) = obs.at(c, y + margin, x + margin);
        pair.render.at(c, y, x) = ren.at(c, y + margin, x + margin);
      }
  return pair;
}

TEST(ImageShift, ApplyImageShiftFollowsTheConvention) {
  // out(p) = in(p + shift): an integer shift moves content by exactly that much, with the
  // border value repeated (border padding).
  util::ImageF in(1, 4, 5);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) in.at(0, y, x) = static_cast<float>(10 * y + x);
  const util::ImageF out = ApplyImageShift(in, 1.0, -1.0);
  EXPECT_FLOAT_EQ(out.at(0, 1, 0), in.at(0, 0, 1));
  EXPECT_FLOAT_EQ(out.at(0, 2, 3), in.at(0, 1, 4));
  EXPECT_FLOAT_EQ(out.at(0, 2, 4), in.at(0, 1, 4));  // clamped at the right border
  EXPECT_FLOAT_EQ(out.at(0, 0, 2), in.at(0, 0, 3));  // clamped at the top border
  const util::ImageF half = ApplyImageShift(in, 0.5, 0.25);
  EXPECT_FLOAT_EQ(half.at(0, 1, 1), 0.75f * 11.5f + 0.25f * 21.5f);
}

TEST(ImageShift, BackwardMatchesFiniteDifferences) {
  // L = Σ g · ApplyImageShift(x); dL/dx from the adjoint versus central differences, at
  // interior and border pixels, for shifts with and without clamping.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  util::ImageF x(2, 7, 9), g(2, 7, 9);
  for (float& v : x.data()) v = u(rng);
  for (float& v : g.data()) v = u(rng);
  for (const auto& [dx, dy] : {std::pair{0.3, -0.7}, std::pair{2.5, -1.5}, std::pair{-8.2, 0.0}}) {
    util::ImageF grad(2, 7, 9);
    ApplyImageShiftBackward(g, dx, dy, &grad);
    auto loss = [&](const util::ImageF& image) {
      const util::ImageF out = ApplyImageShift(image, dx, dy);
      double sum = 0;
      for (std::size_t i = 0; i < out.data().size(); ++i)
        sum += double(g.data()[i]) * out.data()[i];
      return sum;
    };
    for (std::size_t k = 0; k < x.data().size(); k += 5) {
      util::ImageF plus = x, minus = x;
      const float eps = 1e-2f;
      plus.data()[k] += eps;
      minus.data()[k] -= eps;
      const double numeric = (loss(plus) - loss(minus)) / (2 * eps);
      EXPECT_NEAR(grad.data()[k], numeric, 1e-4) << "shift " << dx << "," << dy << " index " << k;
    }
  }
}

TEST(ImageShift, DisRecoversASubPixelShiftOfARealImage) {
  EOGS_REQUIRE_JAX068();
  for (const auto& [dx, dy] : {std::pair{2.5, -1.5}, std::pair{-0.3, 0.7}}) {
    const ShiftedPair p = MakePair(dx, dy);
    const ImageShift s = EstimateImageShift(p.observation, p.render, ShiftOptions{});
    EXPECT_TRUE(s.accepted);
    EXPECT_NEAR(s.dx_px, dx, 0.1);
    EXPECT_NEAR(s.dy_px, dy, 0.1);
    EXPECT_NEAR(s.magnitude_px, 0.5 * (std::abs(dx) + std::abs(dy)), 0.1);
    // DIS medium estimates at half resolution: every second pixel per axis of the 304 × 304
    // inside the 8 px border enters the reduction.
    EXPECT_EQ(s.num_pixels, 152 * 152);
    // The mean reduction agrees on a pure translation.
    ShiftOptions mean;
    mean.reduction = ShiftReduction::kMean;
    const ImageShift m = EstimateImageShift(p.observation, p.render, mean);
    EXPECT_NEAR(m.dx_px, dx, 0.1);
    EXPECT_NEAR(m.dy_px, dy, 0.1);
  }
}

// Without the variational refinement the dense field is rougher but its median is not: the
// same shifts within 0.1 px, and within 0.05 px of the refined estimate.
TEST(ImageShift, DisWithoutRefinementRecoversTheSameShift) {
  EOGS_REQUIRE_JAX068();
  for (const auto& [dx, dy] : {std::pair{2.5, -1.5}, std::pair{-0.3, 0.7}}) {
    const ShiftedPair p = MakePair(dx, dy);
    ShiftOptions o;
    o.dis_refinement_iterations = 0;
    const ImageShift s = EstimateImageShift(p.observation, p.render, o);
    const ImageShift refined = EstimateImageShift(p.observation, p.render, ShiftOptions{});
    EXPECT_TRUE(s.accepted);
    EXPECT_NEAR(s.dx_px, dx, 0.1);
    EXPECT_NEAR(s.dy_px, dy, 0.1);
    EXPECT_NEAR(s.dx_px, refined.dx_px, 0.05);
    EXPECT_NEAR(s.dy_px, refined.dy_px, 0.05);
    // The refinement is what smooths the field: without it the flow spreads more.
    EXPECT_GT(s.spread_px, refined.spread_px);
  }
}

TEST(ImageShift, PhaseCorrelationRecoversASubPixelShiftOfARealImage) {
  EOGS_REQUIRE_JAX068();
  const ShiftedPair p = MakePair(2.5, -1.5);
  ShiftOptions o;
  o.estimator = ShiftEstimator::kPhaseCorrelate;
  const ImageShift s = EstimateImageShift(p.observation, p.render, o);
  EXPECT_TRUE(s.accepted);
  EXPECT_NEAR(s.dx_px, 2.5, 0.1);
  EXPECT_NEAR(s.dy_px, -1.5, 0.1);
  EXPECT_GT(s.response, 0.1);
}

// ECC fits the translation directly (no dense field to reduce) and is invariant to a gain and
// offset between the images: with the render at 0.6× contrast plus 0.2 it is within 0.04 px
// (measured: 0.002–0.028), where DIS, which assumes constant brightness, is off by up to 0.14.
TEST(ImageShift, EccRecoversASubPixelShiftOfARealImageUnderAGainAndOffset) {
  EOGS_REQUIRE_JAX068();
  for (const auto& [dx, dy] : {std::pair{2.5, -1.5}, std::pair{-0.3, 0.7}}) {
    ShiftedPair p = MakePair(dx, dy);
    for (float& v : p.render.data()) v = 0.6f * v + 0.2f;
    ShiftOptions o;
    o.estimator = ShiftEstimator::kEcc;
    const ImageShift s = EstimateImageShift(p.observation, p.render, o);
    EXPECT_TRUE(s.accepted);
    EXPECT_NEAR(s.dx_px, dx, 0.04);
    EXPECT_NEAR(s.dy_px, dy, 0.04);
    EXPECT_GT(s.response, 0.9);
    EXPECT_EQ(s.num_pixels, 304 * 304);  // inside the 8 px border
  }
}

TEST(ImageShift, ShiftsAboveTheGateAreRejected) {
  EOGS_REQUIRE_JAX068();
  // (|7| + |4|)/2 = 5.5 px >= 5: measured, but not accepted.
  const ShiftedPair p = MakePair(7.0, 4.0);
  for (ShiftEstimator e :
       {ShiftEstimator::kDis, ShiftEstimator::kPhaseCorrelate, ShiftEstimator::kEcc}) {
    ShiftOptions o;
    o.estimator = e;
    const ImageShift s = EstimateImageShift(p.observation, p.render, o);
    EXPECT_FALSE(s.accepted);
    EXPECT_NEAR(s.dx_px, 7.0, 0.25);
    EXPECT_NEAR(s.dy_px, 4.0, 0.25);
  }
}

TEST(ImageShift, WeightsMaskPixelsOut) {
  EOGS_REQUIRE_JAX068();
  // The right half of the render is replaced by unrelated content (another part of the image)
  // and masked out: the weighted estimate still recovers the shift.
  ShiftedPair p = MakePair(1.25, 0.5);
  const util::ImageF other = JaxWindow(420, 60, 320);
  util::ImageF weights(1, 320, 320, 1.0f);
  for (int y = 0; y < 320; ++y)
    for (int x = 160; x < 320; ++x) {
      weights.at(0, y, x) = 0.0f;
      for (int c = 0; c < 3; ++c) p.render.at(c, y, x) = other.at(c, y, x);
    }
  const ImageShift s = EstimateImageShift(p.observation, p.render, ShiftOptions{}, &weights);
  EXPECT_TRUE(s.accepted);
  EXPECT_NEAR(s.dx_px, 1.25, 0.1);
  EXPECT_NEAR(s.dy_px, 0.5, 0.1);
  EXPECT_LT(s.num_pixels, 320 * 170);
  ShiftOptions ecc;
  ecc.estimator = ShiftEstimator::kEcc;
  const ImageShift e = EstimateImageShift(p.observation, p.render, ecc, &weights);
  EXPECT_TRUE(e.accepted);
  EXPECT_NEAR(e.dx_px, 1.25, 0.05);
  EXPECT_NEAR(e.dy_px, 0.5, 0.05);
  EXPECT_EQ(e.num_pixels, 304 * (160 - 8));  // the unmasked half inside the border
}

TEST(ImageShift, ConstantImagesAreNotAccepted) {
  const util::ImageF flat(1, 64, 64, 0.5f);
  for (ShiftEstimator e : {ShiftEstimator::kDis, ShiftEstimator::kEcc}) {
    ShiftOptions o;
    o.estimator = e;
    const ImageShift s = EstimateImageShift(flat, flat, o);
    EXPECT_FALSE(s.accepted);
    EXPECT_EQ(s.num_pixels, 0);
  }
}

TEST(ImageShift, NamesMapToEnums) {
  EXPECT_EQ(ShiftEstimatorFromName("dis"), ShiftEstimator::kDis);
  EXPECT_EQ(ShiftEstimatorFromName("phase_correlate"), ShiftEstimator::kPhaseCorrelate);
  EXPECT_EQ(ShiftEstimatorFromName("ecc"), ShiftEstimator::kEcc);
  EXPECT_FALSE(ShiftEstimatorFromName("raft"));
  EXPECT_EQ(DisPresetFromName("medium"), DisPreset::kMedium);
  EXPECT_EQ(DisPresetFromName("ultrafast"), DisPreset::kUltrafast);
  EXPECT_FALSE(DisPresetFromName("slow"));
  EXPECT_EQ(ShiftReductionFromName("mean"), ShiftReduction::kMean);
  EXPECT_FALSE(ShiftReductionFromName("mode"));
}

}  // namespace
}  // namespace eogs::flow
