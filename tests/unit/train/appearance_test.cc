#include "train/appearance.h"

#include "gradient_check.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eogs::train {
namespace {

using testing::ExpectGradientMatches;
using testing::RandomValues;
using ImageD = util::Image<double>;

double WeightedSum(const ImageD& img, const std::vector<double>& weights) {
  double s = 0;
  for (std::size_t i = 0; i < img.data().size(); ++i) s += img.data()[i] * weights[i];
  return s;
}

ShadowMapping TestMapping() {
  ShadowMapping m;
  m.q_u = 0.03;
  m.q_v = -0.02;
  return m;
}

TEST(ShadowFactor, LitInShadowAndOutOfFrame) {
  ShadowMapping m = TestMapping();
  ImageD altitude(1, 2, 2, 1.0);
  ImageD sun(1, 4, 4, 6.0);  // the surface seen by the sun is 5 m above the pixels
  ImageD l;
  ShadowFactor(altitude, sun, m, &l);
  for (double v : l.data()) EXPECT_NEAR(v, std::exp(0.4 * -5.0), 1e-9);
  sun = ImageD(1, 4, 4, 0.5);  // below the pixels: lit
  ShadowFactor(altitude, sun, m, &l);
  for (double v : l.data()) EXPECT_EQ(v, 1.0);
  // A huge altitude moves (u', v') out of the sun raster: sampled −100 => lit.
  altitude = ImageD(1, 2, 2, 200.0);
  sun = ImageD(1, 4, 4, 300.0);
  ShadowFactor(altitude, sun, m, &l);
  for (double v : l.data()) EXPECT_EQ(v, 1.0);
}

TEST(ShadowFactor, GradientsWrtBothAltitudeMapsMatchFiniteDifferences) {
  const ShadowMapping m = TestMapping();
  const int w = 7, h = 6;
  ImageD altitude(1, h, w), sun(1, 2 * h, 2 * w);
  altitude.data() = RandomValues(altitude.data().size(), 0.0, 4.0, 11);
  sun.data() = RandomValues(sun.data().size(), 2.0, 9.0, 12);
  const std::vector<double> r = RandomValues(altitude.data().size(), -1.0, 1.0, 13);
  const auto loss = [&] {
    ImageD l;
    ShadowFactor(altitude, sun, m, &l);
    return WeightedSum(l, r);
  };
  ImageD dL_dl(1, h, w);
  dL_dl.data() = r;
  ImageD g_alt(1, h, w), g_sun(1, 2 * h, 2 * w);
  ShadowFactorBackward(altitude, sun, m, dL_dl, &g_alt, &g_sun);
  // Some pixels must be in shadow and get a coordinate term, or the test would prove little.
  int nonzero = 0;
  for (double g : g_sun.data()) nonzero += g != 0;
  EXPECT_GT(nonzero, 20);
  ExpectGradientMatches(&altitude.data(), g_alt.data(), loss, 1e-6, 1e-6, "altitude");
  ExpectGradientMatches(&sun.data(), g_sun.data(), loss, 1e-6, 1e-6, "sun altitude");
}

// The window of a full raster as its own image.
ImageD Crop(const ImageD& full, const SunRasterWindow& w) {
  ImageD crop(1, w.height, w.width);
  for (int y = 0; y < w.height; ++y)
    for (int x = 0; x < w.width; ++x)
      crop.plane(0)[y * w.width + x] = full.plane(0)[(w.y0 + y) * full.width() + w.x0 + x];
  return crop;
}

TEST(ShadowFactor, LookupWindowGivesTheFullRastersFactorAndGradients) {
  // 40 × 30 view, 80 × 60 sun raster, altitudes over 20 m: the lookup reads a sheared part.
  const ShadowMapping full_mapping = TestMapping();
  const int w = 40, h = 30, ws = 80, hs = 60;
  ImageD altitude(1, h, w), sun(1, hs, ws);
  altitude.data() = RandomValues(altitude.data().size(), 0.0, 20.0, 21);
  sun.data() = RandomValues(sun.data().size(), 0.0, 25.0, 22);
  const SunRasterWindow window = ShadowLookupWindow(altitude, full_mapping, ws, hs);
  ASSERT_EQ(window.full_width, ws);
  EXPECT_LT(window.width * window.height, ws * hs / 2);  // it is worth it
  ShadowMapping mapping = full_mapping;
  mapping.window = window;
  const ImageD sun_window = Crop(sun, window);

  ImageD l_full, l_window;
  ShadowFactor(altitude, sun, full_mapping, &l_full);
  ShadowFactor(altitude, sun_window, mapping, &l_window);
  int shadowed = 0;
  for (std::size_t i = 0; i < l_full.data().size(); ++i) {
    EXPECT_NEAR(l_window.data()[i], l_full.data()[i], 1e-12) << i;
    shadowed += l_full.data()[i] < 1;
  }
  EXPECT_GT(shadowed, 100);

  ImageD dL_dl(1, h, w);
  dL_dl.data() = RandomValues(dL_dl.data().size(), -1.0, 1.0, 23);
  ImageD g_alt_full(1, h, w), g_sun_full(1, hs, ws), g_alt(1, h, w),
      g_sun(1, window.height, window.width);
  ShadowFactorBackward(altitude, sun, full_mapping, dL_dl, &g_alt_full, &g_sun_full);
  ShadowFactorBackward(altitude, sun_window, mapping, dL_dl, &g_alt, &g_sun);
  for (std::size_t i = 0; i < g_alt.data().size(); ++i)
    EXPECT_NEAR(g_alt.data()[i], g_alt_full.data()[i], 1e-9) << i;
  // Inside the window the sun-raster gradients agree; outside it the full raster got none.
  const ImageD g_sun_full_window = Crop(g_sun_full, window);
  for (std::size_t i = 0; i < g_sun.data().size(); ++i)
    EXPECT_NEAR(g_sun.data()[i], g_sun_full_window.data()[i], 1e-12) << i;
  double outside = 0, inside = 0;
  for (double g : g_sun_full.data()) outside += std::abs(g);
  for (double g : g_sun_full_window.data()) inside += std::abs(g);
  EXPECT_GT(inside, 0);
  EXPECT_NEAR(outside, inside, 1e-9);
}

TEST(ShadowFactor, SamplingCoordinateTermIsPresent) {
  // With a sun raster that varies in u', the derivative w.r.t. a differs from the direct term.
  ShadowMapping m = TestMapping();
  ImageD altitude(1, 1, 1, 1.0);
  ImageD sun(1, 2, 2);
  sun.data() = {4.0, 8.0, 4.0, 8.0};
  ImageD dL_dl(1, 1, 1, 1.0), g_alt(1, 1, 1), g_sun(1, 2, 2);
  ShadowFactorBackward(altitude, sun, m, dL_dl, &g_alt, &g_sun);
  ImageD l;
  ShadowFactor(altitude, sun, m, &l);
  const double direct = 0.4 * l.data()[0];
  EXPECT_GT(std::abs(g_alt.data()[0] - direct), 1e-3);
}

TEST(Appearance, IdentityWithoutShadowIsTheRawRender) {
  const ViewAppearance a = ViewAppearance::Identity(3);
  ImageD raw(3, 2, 3);
  raw.data() = RandomValues(raw.data().size(), 0.0, 1.0, 20);
  ImageD out;
  ApplyAppearance(a, raw, static_cast<const ImageD*>(nullptr), &out);
  EXPECT_EQ(out.data(), raw.data());
  EXPECT_EQ(a.in_shadow, std::vector<double>(3, 0.05));
}

TEST(Appearance, GradientsMatchFiniteDifferences) {
  for (const int d : {3, 1}) {
    ViewAppearance a = ViewAppearance::Identity(d);
    a.colour_matrix = RandomValues(a.colour_matrix.size(), -0.5, 1.5, 30 + d);
    a.colour_bias = RandomValues(d, -0.2, 0.2, 31 + d);
    a.in_shadow = RandomValues(d, 0.0, 0.3, 32 + d);
    ImageD raw(d, 4, 5), shadow(1, 4, 5);
    raw.data() = RandomValues(raw.data().size(), 0.0, 1.0, 33);
    shadow.data() = RandomValues(shadow.data().size(), 0.0, 1.0, 34);
    const std::vector<double> r = RandomValues(raw.data().size(), -1.0, 1.0, 35);
    const auto loss = [&] {
      ImageD out;
      ApplyAppearance(a, raw, &shadow, &out);
      return WeightedSum(out, r);
    };
    ImageD dL_dout(d, 4, 5);
    dL_dout.data() = r;
    ImageD g_raw(d, 4, 5), g_shadow(1, 4, 5);
    AppearanceGrads g = AppearanceGrads::ZerosLike(a);
    ApplyAppearanceBackward(a, raw, &shadow, dL_dout, &g_raw, &g_shadow, &g);
    ExpectGradientMatches(&raw.data(), g_raw.data(), loss, 1e-6, 1e-7, "raw");
    ExpectGradientMatches(&shadow.data(), g_shadow.data(), loss, 1e-6, 1e-7, "shadow");
    ExpectGradientMatches(&a.colour_matrix, g.dL_dcolour_matrix, loss, 1e-6, 1e-7, "matrix");
    ExpectGradientMatches(&a.colour_bias, g.dL_dcolour_bias, loss, 1e-6, 1e-7, "bias");
    ExpectGradientMatches(&a.in_shadow, g.dL_din_shadow, loss, 1e-6, 1e-7, "gamma");
  }
}

TEST(Appearance, ShadowThenAppearanceChainMatchesFiniteDifferences) {
  // The full path of METHOD §3.5–3.6 from both altitude renders to the shaded image.
  const ShadowMapping m = TestMapping();
  const int w = 5, h = 4;
  ViewAppearance a = ViewAppearance::Identity(3);
  a.in_shadow = {0.1, 0.2, 0.05};
  ImageD raw(3, h, w), altitude(1, h, w), sun(1, 2 * h, 2 * w);
  raw.data() = RandomValues(raw.data().size(), 0.0, 1.0, 40);
  altitude.data() = RandomValues(altitude.data().size(), 0.0, 4.0, 41);
  sun.data() = RandomValues(sun.data().size(), 2.0, 9.0, 42);
  const std::vector<double> r = RandomValues(raw.data().size(), -1.0, 1.0, 43);
  const auto loss = [&] {
    ImageD l, out;
    ShadowFactor(altitude, sun, m, &l);
    ApplyAppearance(a, raw, &l, &out);
    return WeightedSum(out, r);
  };
  ImageD l;
  ShadowFactor(altitude, sun, m, &l);
  ImageD dL_dout(3, h, w);
  dL_dout.data() = r;
  ImageD g_raw(3, h, w), g_l(1, h, w), g_alt(1, h, w), g_sun(1, 2 * h, 2 * w);
  AppearanceGrads g = AppearanceGrads::ZerosLike(a);
  ApplyAppearanceBackward(a, raw, &l, dL_dout, &g_raw, &g_l, &g);
  ShadowFactorBackward(altitude, sun, m, g_l, &g_alt, &g_sun);
  ExpectGradientMatches(&altitude.data(), g_alt.data(), loss, 1e-6, 1e-6, "altitude");
  ExpectGradientMatches(&sun.data(), g_sun.data(), loss, 1e-6, 1e-6, "sun");
  ExpectGradientMatches(&a.in_shadow, g.dL_din_shadow, loss, 1e-6, 1e-7, "gamma");
}

TEST(Appearance, AverageOfTwoViews) {
  ViewAppearance a = ViewAppearance::Identity(3), b = ViewAppearance::Identity(3);
  b.colour_bias = {0.2, 0.4, 0.6};
  b.in_shadow = {0.15, 0.15, 0.15};
  const ViewAppearance mean = AverageAppearance({a, b});
  EXPECT_DOUBLE_EQ(mean.colour_bias[1], 0.2);
  EXPECT_DOUBLE_EQ(mean.in_shadow[0], 0.1);
  EXPECT_DOUBLE_EQ(mean.colour_matrix[0], 1.0);
}

}  // namespace
}  // namespace eogs::train
