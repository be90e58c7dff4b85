#include "splat/bilinear_sampler.h"

#include "camera/pixel_convention.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace eogs::splat {
namespace {

util::ImageF RandomImage(int c, int h, int w, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  util::ImageF image(c, h, w);
  for (float& v : image.data()) v = unit(rng);
  return image;
}

TEST(SampleBilinear, PixelCentresReturnPixelValues) {
  const util::ImageF image = RandomImage(2, 5, 7, 1);
  util::ImageF uv(2, 5, 7);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 7; ++x) {
      uv.at(0, y, x) = static_cast<float>(camera::NormalizedFromPixel(x, 7));
      uv.at(1, y, x) = static_cast<float>(camera::NormalizedFromPixel(y, 5));
    }
  }
  for (SamplerPadding padding : {SamplerPadding::kZeros, SamplerPadding::kBorder}) {
    const util::ImageF out = SampleBilinear(image, uv, {padding, std::nullopt});
    for (std::size_t i = 0; i < out.data().size(); ++i)
      EXPECT_NEAR(out.data()[i], image.data()[i], 1e-6);
  }
}

TEST(SampleBilinear, HalfwayAndPaddingModes) {
  util::ImageF image(1, 1, 2);
  image.at(0, 0, 0) = 1.0f;
  image.at(0, 0, 1) = 3.0f;
  util::ImageF uv(2, 1, 3);
  uv.at(0, 0, 0) = 0.0f;   // between the two pixel centres (−0.5, +0.5)
  uv.at(0, 0, 1) = -1.0f;  // left outer edge: half a pixel left of centre 0
  uv.at(0, 0, 2) = 1.5f;   // out of range
  const util::ImageF zeros = SampleBilinear(image, uv, {SamplerPadding::kZeros, std::nullopt});
  EXPECT_FLOAT_EQ(zeros.at(0, 0, 0), 2.0f);
  EXPECT_FLOAT_EQ(zeros.at(0, 0, 1), 0.5f);  // half of pixel 0, half zero
  const util::ImageF border = SampleBilinear(image, uv, {SamplerPadding::kBorder, std::nullopt});
  EXPECT_FLOAT_EQ(border.at(0, 0, 1), 1.0f);
  EXPECT_FLOAT_EQ(border.at(0, 0, 2), 3.0f);
  const util::ImageF filled = SampleBilinear(image, uv, {SamplerPadding::kZeros, -100.0f});
  EXPECT_FLOAT_EQ(filled.at(0, 0, 2), -100.0f);
  EXPECT_FLOAT_EQ(filled.at(0, 0, 1), 0.5f);  // |u| = 1 is still in range
}

// Gradients to image values and coordinates against central finite differences (double sums of
// float samples; coordinates away from pixel centres, where bilinear is not differentiable).
TEST(SampleBilinearBackward, MatchesFiniteDifferences) {
  const int c = 2, h = 6, w = 9, hq = 4, wq = 5;
  for (SamplerPadding padding : {SamplerPadding::kZeros, SamplerPadding::kBorder}) {
    util::ImageF image = RandomImage(c, h, w, 3);
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> coord(-1.15f, 1.15f);
    util::ImageF uv(2, hq, wq);
    for (float& v : uv.data()) v = coord(rng);
    const util::ImageF weights = RandomImage(c, hq, wq, 5);
    auto loss = [&]() {
      const util::ImageF out = SampleBilinear(image, uv, {padding, std::nullopt});
      double l = 0.0;
      for (std::size_t i = 0; i < out.data().size(); ++i)
        l += double(weights.data()[i]) * out.data()[i];
      return l;
    };
    util::ImageF dL_dimage(c, h, w), dL_duv(2, hq, wq);
    SampleBilinearBackward(image, uv, {padding, std::nullopt}, weights, &dL_dimage, &dL_duv);
    for (std::size_t i = 0; i < image.data().size(); ++i) {
      const float saved = image.data()[i];
      image.data()[i] = saved + 0.25f;
      const double lp = loss();
      image.data()[i] = saved - 0.25f;
      const double lm = loss();
      image.data()[i] = saved;
      EXPECT_NEAR(dL_dimage.data()[i], (lp - lm) / 0.5, 1e-5);
    }
    int checked = 0;
    for (std::size_t i = 0; i < uv.data().size(); ++i) {
      const float saved = uv.data()[i];
      // Bilinear interpolation has kinks at pixel centres: skip coordinates within the step.
      const double p = camera::PixelFromNormalized(saved, i < uv.plane_size() ? w : h);
      if (std::abs(p - std::round(p)) < 0.02) continue;
      ++checked;
      const float step = 1e-3f;
      uv.data()[i] = saved + step;
      const double lp = loss();
      uv.data()[i] = saved - step;
      const double lm = loss();
      uv.data()[i] = saved;
      const double numeric = (lp - lm) / (2.0 * step);
      EXPECT_NEAR(dL_duv.data()[i], numeric, 1e-3 * std::max(1.0, std::abs(numeric)))
          << "uv[" << i << "]";
    }
    EXPECT_GT(checked, 30);
  }
}

TEST(SampleBilinearBackward, OutOfRangeFillHasNoGradient) {
  const util::ImageF image = RandomImage(1, 4, 4, 6);
  util::ImageF uv(2, 1, 1);
  uv.at(0, 0, 0) = 1.01f;
  uv.at(1, 0, 0) = 0.0f;
  util::ImageF dL_dimage(1, 4, 4), dL_duv(2, 1, 1);
  util::ImageF upstream(1, 1, 1, 1.0f);
  SampleBilinearBackward(
      image, uv, {SamplerPadding::kBorder, -100.0f}, upstream, &dL_dimage, &dL_duv);
  for (float v : dL_dimage.data()) EXPECT_EQ(v, 0.0f);
  EXPECT_EQ(dL_duv.at(0, 0, 0), 0.0f);
}

}  // namespace
}  // namespace eogs::splat
