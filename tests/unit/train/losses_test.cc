#include "train/losses.h"

#include "gradient_check.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eogs::train {
namespace {

using testing::ExpectGradientMatches;
using testing::RandomValues;
using ImageD = util::Image<double>;

ImageD RandomImage(int c, int h, int w, unsigned seed) {
  ImageD img(c, h, w);
  img.data() = RandomValues(img.data().size(), 0.0, 1.0, seed);
  return img;
}

TEST(L1Loss, ValueAndGradientMatchFiniteDifferences) {
  ImageD pred = RandomImage(3, 5, 4, 1);
  const ImageD target = RandomImage(3, 5, 4, 2);
  ImageD grad(3, 5, 4);
  const double value = L1Loss(pred, target, 0.7, &grad);
  double expected = 0;
  for (std::size_t i = 0; i < pred.data().size(); ++i)
    expected += std::abs(pred.data()[i] - target.data()[i]);
  EXPECT_NEAR(value, expected / 60.0, 1e-12);
  ExpectGradientMatches(&pred.data(), grad.data(), [&] { return 0.7 * L1Loss(pred, target); });
}

TEST(Ssim, IdenticalImagesGiveOne) {
  const ImageD img = RandomImage(3, 12, 13, 3);
  EXPECT_NEAR(Ssim(img, img), 1.0, 1e-12);
}

TEST(Ssim, ConstantImagesMatchTheClosedForm) {
  // Far from the borders the zero padding does not matter only for a window that fits; use a
  // 1×1 window (σ irrelevant): S = (2xy + C1)(C2)/((x² + y² + C1)(C2)) per pixel.
  ImageD x(1, 4, 4, 0.3), y(1, 4, 4, 0.6);
  SsimOptions options;
  options.window = 1;
  const double expected = (2 * 0.3 * 0.6 + 1e-4) / (0.09 + 0.36 + 1e-4);
  EXPECT_NEAR(Ssim(x, y, options), expected, 1e-12);
}

TEST(Ssim, GradientMatchesFiniteDifferences) {
  // 14×15 so that the 11×11 window sees borders, interior and the zero padding.
  ImageD pred = RandomImage(2, 14, 15, 4);
  const ImageD target = RandomImage(2, 14, 15, 5);
  ImageD grad(2, 14, 15);
  Ssim(pred, target, {}, 1.0, &grad);
  ExpectGradientMatches(
      &pred.data(), grad.data(), [&] { return Ssim(pred, target); }, 1e-6, 1e-5, "ssim");
}

TEST(Ssim, CachedTargetMomentsGiveTheSameValueAndGradient) {
  const ImageD pred = RandomImage(3, 14, 15, 7);
  const ImageD target = RandomImage(3, 14, 15, 8);
  SsimOptions options;
  options.window = 7;
  const SsimTargetMoments<double> moments = ComputeSsimTargetMoments(target, options);
  ImageD grad(3, 14, 15), grad_cached(3, 14, 15);
  const double value = Ssim(pred, target, options, 0.3, &grad);
  const double cached = Ssim(pred, target, options, 0.3, &grad_cached, &moments);
  EXPECT_EQ(value, cached);
  EXPECT_EQ(grad.data(), grad_cached.data());
  // Moments of another window are refused, not silently used.
  SsimOptions other = options;
  other.window = 11;
  EXPECT_ANY_THROW(Ssim(pred, target, other, 1.0, static_cast<ImageD*>(nullptr), &moments));
}

TEST(PhotometricLoss, CombinesL1AndDssimWithLambda) {
  ImageD pred = RandomImage(3, 13, 12, 6);
  const ImageD target = RandomImage(3, 13, 12, 7);
  ImageD grad(3, 13, 12);
  const PhotometricLossValue v = PhotometricLoss(pred, target, 0.2, {}, 1.0, &grad);
  EXPECT_NEAR(v.total, 0.8 * L1Loss(pred, target) + 0.2 * (1 - Ssim(pred, target)), 1e-12);
  ExpectGradientMatches(
      &pred.data(),
      grad.data(),
      [&] { return PhotometricLoss(pred, target, 0.2).total; },
      1e-6,
      1e-5,
      "photometric");
}

TEST(PhotometricLoss, FloatMatchesDouble) {
  const ImageD pred = RandomImage(3, 20, 17, 8);
  const ImageD target = RandomImage(3, 20, 17, 9);
  util::ImageF pf(3, 20, 17), tf(3, 20, 17);
  for (std::size_t i = 0; i < pred.data().size(); ++i) {
    pf.data()[i] = static_cast<float>(pred.data()[i]);
    tf.data()[i] = static_cast<float>(target.data()[i]);
  }
  EXPECT_NEAR(PhotometricLoss(pf, tf, 0.2).total, PhotometricLoss(pred, target, 0.2).total, 1e-5);
}

TEST(OpacitySparsityLoss, ValueAndGradient) {
  std::vector<float> logits = {-4.6f, 0.0f, 2.0f};
  std::vector<float> grad(3, 0.0f);
  const double value = OpacitySparsityLoss(logits, 5, 0.1, &grad);
  const auto sig = [](double x) { return 1 / (1 + std::exp(-x)); };
  EXPECT_NEAR(value, (sig(-4.6) + sig(0.0) + sig(2.0)) / 5, 1e-7);
  for (int k = 0; k < 3; ++k) {
    const double s = sig(logits[k]);
    EXPECT_NEAR(grad[k], 0.1 * s * (1 - s) / 5, 1e-8);
  }
}

TEST(ShadowEntropyLoss, GradientMatchesFiniteDifferencesInsideAndOutsideTheClip) {
  ImageD l(1, 2, 4);
  l.data() = {0.01, 0.04, 0.2, 0.5, 0.7, 0.9, 0.97, 0.6};
  ImageD grad(1, 2, 4);
  ShadowEntropyLoss(l, 0.01, &grad);
  ExpectGradientMatches(&l.data(), grad.data(), [&] { return 0.01 * ShadowEntropyLoss(l); });
  // Value at l = 0.5: −(0.5 log2 0.5 + 0.5 log2 0.5) = 1 per pixel.
  ImageD half(1, 1, 2, 0.5);
  EXPECT_NEAR(ShadowEntropyLoss(half), 1.0, 1e-12);
}

}  // namespace
}  // namespace eogs::train
