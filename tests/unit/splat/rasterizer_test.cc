#include "splat/rasterizer.h"

#include "test_scenes.h"

#include "camera/affine_camera.h"
#include "camera/pixel_convention.h"
#include "splat/reference_rasterizer.h"
#include "util/error.h"
#include "util/parallel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <utility>

namespace eogs::splat {
namespace {

using test::RandomScene;
using test::TestCamera;

RenderSettings Settings(int d, RasterKernel kernel, int tile_size, bool tight) {
  RenderSettings s;
  for (int c = 0; c < d; ++c) s.background.push_back(0.2f + 0.3f * c);
  s.background_altitude_m = 3.0f;
  s.kernel = kernel;
  s.tile_size = tile_size;
  s.tight_bounds = tight;
  return s;
}

struct Variant {
  RasterKernel kernel;
  int tile_size;
  bool tight;
  std::string name;
};

// Every kernel this build can run (the vectorized ones depend on the CPU).
std::vector<Variant> AvailableVariants() {
  std::vector<Variant> v = {{RasterKernel::kScalar, 8, true, "scalar-8-tight"},
                            {RasterKernel::kScalar, 16, false, "scalar-16-3sigma"}};
  if (RasterKernelAvailable(RasterKernel::kAvx2))
    v.push_back({RasterKernel::kAvx2, 8, true, "avx2"});
  if (RasterKernelAvailable(RasterKernel::kAvx512)) {
    v.push_back({RasterKernel::kAvx512, 8, true, "avx512"});
  }
  return v;
}
const std::vector<Variant> kVariants = AvailableVariants();

double MaxAbsDiff(const util::ImageF& a, const util::Image<double>& b) {
  EXPECT_EQ(a.data().size(), b.data().size());
  double m = 0.0;
  for (std::size_t i = 0; i < a.data().size(); ++i)
    m = std::max(m, std::abs(a.data()[i] - b.data()[i]));
  return m;
}

struct SceneCase {
  int width, height, n, d;
  double sigma_min, sigma_max;
  std::uint32_t seed;
};

class ForwardVsReference : public ::testing::TestWithParam<SceneCase> {};

TEST_P(ForwardVsReference, MatchesBruteForce) {
  const SceneCase sc = GetParam();
  const double px_per_unit = 0.5 * sc.width;
  const camera::AffineCamera cam = TestCamera(sc.width, sc.height, px_per_unit);
  const GaussianModel model =
      RandomScene(sc.n, sc.d, sc.seed, cam, px_per_unit, sc.sigma_min, sc.sigma_max);
  const RenderSettings base = Settings(sc.d, RasterKernel::kScalar, 8, true);
  const std::vector<double> bg(base.background.begin(), base.background.end());
  const ReferenceOutput ref = ReferenceRasterize(model, cam, bg, base.background_altitude_m);
  double ref_opacity_sum = 0.0;
  for (double o : ref.opacity.data()) ref_opacity_sum += o;
  EXPECT_GT(ref_opacity_sum, 0.1 * sc.width * sc.height) << "scene should cover the view";
  for (const Variant& v : kVariants) {
    RenderState state;
    const RenderOutput out =
        RasterizeForward(model, cam, Settings(sc.d, v.kernel, v.tile_size, v.tight), &state);
    EXPECT_LE(MaxAbsDiff(out.features, ref.features), 1e-4) << v.name;
    EXPECT_LE(MaxAbsDiff(out.altitude_m, ref.altitude_m), 1e-3) << v.name;
    EXPECT_LE(MaxAbsDiff(out.opacity, ref.opacity), 1e-4) << v.name;
    EXPECT_GT(out.num_contributions, 0) << v.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    RandomScenes,
    ForwardVsReference,
    ::testing::Values(SceneCase{16, 16, 5, 3, 1.0, 3.0, 1},      // tiny, one or two tiles
                      SceneCase{37, 29, 60, 3, 0.5, 4.0, 2},     // partial tiles at both borders
                      SceneCase{64, 48, 400, 1, 0.7, 6.0, 3},    // d = 1, large Gaussians
                      SceneCase{96, 80, 3000, 3, 0.3, 2.5, 4}),  // deep: pixels saturate
    [](const ::testing::TestParamInfo<SceneCase>& p) { return "case" + std::to_string(p.index); });

TEST(Forward, GaussianOnTileCornerAndOutsideImage) {
  const int w = 24, h = 24;
  camera::AffineCamera cam;
  cam.width = w;
  cam.height = h;
  cam.A << 1, 0, 0, 0, 1, 0, 0, 0, 100;  // u = x: 12 px per world unit
  GaussianModel m;
  m.Resize(3, 3);
  const double centres[3][2] = {{7.5, 7.5}, {25.0, 10.0}, {-1.5, 23.8}};  // pixels
  for (int g = 0; g < 3; ++g) {
    m.means[3 * g] = static_cast<float>(camera::NormalizedFromPixel(centres[g][0], w));
    m.means[3 * g + 1] = static_cast<float>(camera::NormalizedFromPixel(centres[g][1], h));
    m.means[3 * g + 2] = 0.1f * g;
    for (int k = 0; k < 3; ++k) m.log_scales[3 * g + k] = static_cast<float>(std::log(2.5 / 12.0));
    m.opacity_logits[g] = 1.0f;
    m.features[3 * g + g] = 1.5f;
  }
  const ReferenceOutput ref_bg = ReferenceRasterize(m, cam, {0.2, 0.5, 0.8}, 3.0);
  for (const Variant& v : kVariants) {
    RenderState state;
    const RenderOutput out =
        RasterizeForward(m, cam, Settings(3, v.kernel, v.tile_size, v.tight), &state);
    EXPECT_LE(MaxAbsDiff(out.features, ref_bg.features), 1e-4) << v.name;
    EXPECT_LE(MaxAbsDiff(out.altitude_m, ref_bg.altitude_m), 1e-3) << v.name;
    // The Gaussian centred outside the right edge still covers the last columns.
    EXPECT_GT(out.opacity.at(0, 10, w - 1), 0.3f) << v.name;
    // Pixels around the tile corner (7, 7)-(8, 8) are covered symmetrically.
    EXPECT_NEAR(out.opacity.at(0, 7, 7), out.opacity.at(0, 8, 8), 1e-5) << v.name;
  }
  EXPECT_GT(ref_bg.opacity.at(0, 23, 0), 0.1);  // centre left of the image, near the bottom
}

TEST(Forward, OrdersByAltitudeHighestFirst) {
  // Two layers over the same pixels: red at altitude z_red, blue at z_blue (world units, 1000 m
  // each). Altitudes far above 200 m and below 0 m must work (no trap).
  const int w = 16, h = 16;
  camera::AffineCamera cam;
  cam.width = w;
  cam.height = h;
  cam.A << 1, 0, 0, 0, 1, 0, 0, 0, 1000;  // 8 px per world unit
  for (const auto& [z_red, z_blue] :
       {std::pair{2.5, 1.5}, std::pair{1.5, 2.5}, std::pair{-0.1, -0.2}}) {
    GaussianModel m;
    m.Resize(2, 3);
    for (int g = 0; g < 2; ++g) {
      m.means[3 * g + 2] = static_cast<float>(g == 0 ? z_red : z_blue);
      for (int k = 0; k < 3; ++k) m.log_scales[3 * g + k] = 0.0f;  // σ = 8 px
      m.opacity_logits[g] = 2.0f;
      for (int c = 0; c < 3; ++c) m.features[3 * g + c] = static_cast<float>(ColourToFeature(0.0));
    }
    m.features[0 * 3 + 0] = static_cast<float>(ColourToFeature(1.0));
    m.features[1 * 3 + 2] = static_cast<float>(ColourToFeature(1.0));
    // Pixel (8, 8) is 0.5 px right of and below both means (at pixel 7.5).
    const double alpha = Sigmoid(2.0) * std::exp(-0.5 * 0.5 / (64.0 + kDilationPx2));
    const double t_final = (1 - alpha) * (1 - alpha);
    const bool red_on_top = z_red > z_blue;
    const double top_m = 1000.0 * std::max(z_red, z_blue), low_m = 1000.0 * std::min(z_red, z_blue);
    for (const Variant& v : kVariants) {
      RenderState state;
      const RenderSettings s = Settings(3, v.kernel, v.tile_size, v.tight);
      const RenderOutput out = RasterizeForward(m, cam, s, &state);
      const double red = out.features.at(0, 8, 8) - t_final * s.background[0];
      const double blue = out.features.at(2, 8, 8) - t_final * s.background[2];
      EXPECT_NEAR(red_on_top ? red : blue, alpha, 1e-5) << v.name;
      EXPECT_NEAR(red_on_top ? blue : red, (1 - alpha) * alpha, 1e-5) << v.name;
      EXPECT_NEAR(out.altitude_m.at(0, 8, 8),
                  alpha * top_m + (1 - alpha) * alpha * low_m + t_final * 3.0,
                  1e-6 * std::abs(top_m) + 1e-4)
          << v.name;
    }
  }
}

// ---- Gradients against central finite differences of the double-precision reference ----

struct LossWeights {
  util::ImageF w_features, w_altitude, w_opacity;
};

LossWeights RandomWeights(int d, int h, int w, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  LossWeights lw{util::ImageF(d, h, w), util::ImageF(1, h, w), util::ImageF(1, h, w)};
  for (float& v : lw.w_features.data()) v = static_cast<float>(normal(rng));
  for (float& v : lw.w_altitude.data()) v = static_cast<float>(0.05 * normal(rng));
  for (float& v : lw.w_opacity.data()) v = static_cast<float>(normal(rng));
  return lw;
}

double ReferenceLoss(const GaussianModel& m,
                     const camera::AffineCamera& cam,
                     const RenderSettings& s,
                     const LossWeights& lw) {
  const ReferenceOutput r =
      ReferenceRasterize(m,
                         cam,
                         std::vector<double>(s.background.begin(), s.background.end()),
                         s.background_altitude_m);
  double loss = 0.0;
  for (std::size_t i = 0; i < r.features.data().size(); ++i)
    loss += lw.w_features.data()[i] * r.features.data()[i];
  for (std::size_t i = 0; i < r.altitude_m.data().size(); ++i) {
    loss += lw.w_altitude.data()[i] * r.altitude_m.data()[i] +
            lw.w_opacity.data()[i] * r.opacity.data()[i];
  }
  return loss;
}

// Central difference of the reference loss in one float parameter, with step h. Returns false
// when a support boundary (3σ or α = 1/255 cut) lies inside the step, detected as a mismatch
// between steps h and h/2: the loss is then not differentiable there.
bool FiniteDifference(const std::function<double(float)>& loss_at,
                      float value,
                      double h,
                      double* out) {
  auto central = [&](double step) {
    const float plus = static_cast<float>(value + step), minus = static_cast<float>(value - step);
    return (loss_at(plus) - loss_at(minus)) / (static_cast<double>(plus) - minus);
  };
  const double full = central(h), half = central(0.5 * h);
  *out = half;
  return std::abs(full - half) <= 1e-4 * std::max(std::abs(half), 1e-3);
}

void ExpectGradientsMatch(int d, RasterKernel kernel, std::uint32_t seed) {
  const int w = 16, h = 16;
  const double px_per_unit = 8.0;
  const camera::AffineCamera cam = TestCamera(w, h, px_per_unit);
  GaussianModel model = RandomScene(5, d, seed, cam, px_per_unit, 1.5, 4.0);
  for (std::size_t g = 0; g < model.size(); ++g)
    model.means[3 * g + 2] = 0.02f * g;  // distinct altitudes
  const RenderSettings settings = Settings(d, kernel, 8, true);
  const LossWeights lw = RandomWeights(d, h, w, seed + 100);

  RenderState state;
  RasterizeForward(model, cam, settings, &state);
  GaussianGrads grads = GaussianGrads::ZerosLike(model);
  CameraGrads cam_grads;
  RasterizeBackward(model,
                    cam,
                    settings,
                    state,
                    {lw.w_features, lw.w_altitude, lw.w_opacity},
                    &grads,
                    &cam_grads);

  int checked = 0, skipped = 0;
  auto check_group = [&](const char* name,
                         std::vector<float>* params,
                         const std::vector<float>& analytic,
                         double step) {
    double group_max = 0.0;
    std::vector<double> numeric(params->size(), 0.0);
    std::vector<bool> ok(params->size(), false);
    for (std::size_t i = 0; i < params->size(); ++i) {
      const float saved = (*params)[i];
      ok[i] = FiniteDifference(
          [&](float v) {
            (*params)[i] = v;
            const double l = ReferenceLoss(model, cam, settings, lw);
            (*params)[i] = saved;
            return l;
          },
          saved,
          step,
          &numeric[i]);
      group_max = std::max(group_max, std::abs(numeric[i]));
    }
    for (std::size_t i = 0; i < params->size(); ++i) {
      if (!ok[i]) {
        ++skipped;
        continue;
      }
      ++checked;
      const double denom = std::max({std::abs(numeric[i]),
                                     std::abs(static_cast<double>(analytic[i])),
                                     1e-3 * group_max,
                                     1e-9});
      EXPECT_LE(std::abs(analytic[i] - numeric[i]) / denom, 1e-3)
          << name << "[" << i << "] analytic " << analytic[i] << " numeric " << numeric[i];
    }
  };
  check_group("means", &model.means, grads.dL_dmeans, 1e-4);
  check_group("log_scales", &model.log_scales, grads.dL_dlog_scales, 1e-4);
  check_group("quats", &model.quats, grads.dL_dquats, 1e-4);
  check_group("opacity_logits", &model.opacity_logits, grads.dL_dopacity_logits, 1e-4);
  check_group("features", &model.features, grads.dL_dfeatures, 1e-3);
  for (int k = 0; k < 2; ++k) {
    camera::AffineCamera plus = cam, minus = cam;
    const double step = 1e-5;
    plus.b[k] += step;
    minus.b[k] -= step;
    const double numeric =
        (ReferenceLoss(model, plus, settings, lw) - ReferenceLoss(model, minus, settings, lw)) /
        (2 * step);
    EXPECT_NEAR(cam_grads.dL_db_uv[k], numeric, 1e-3 * std::max(1.0, std::abs(numeric)))
        << "b[" << k << "]";
  }
  EXPECT_LE(skipped, checked / 10) << "too many parameters sit on a support boundary";
  EXPECT_GT(checked, 50);
}

TEST(Backward, MatchesFiniteDifferencesScalarRgb) {
  ExpectGradientsMatch(3, RasterKernel::kScalar, 12);
}
TEST(Backward, MatchesFiniteDifferencesAvx2) {
  if (!RasterKernelAvailable(RasterKernel::kAvx2)) GTEST_SKIP() << "build has no AVX2 kernel";
  ExpectGradientsMatch(3, RasterKernel::kAvx2, 11);
  ExpectGradientsMatch(1, RasterKernel::kAvx2, 14);
}
TEST(Backward, MatchesFiniteDifferencesAvx512) {
  if (!RasterKernelAvailable(RasterKernel::kAvx512)) GTEST_SKIP() << "build has no AVX-512 kernel";
  ExpectGradientsMatch(3, RasterKernel::kAvx512, 11);
  ExpectGradientsMatch(1, RasterKernel::kAvx512, 13);
}

// ---- Determinism ----

struct RunResult {
  RenderOutput out;
  GaussianGrads grads;
  CameraGrads cam;
};

RunResult RunOnce(int threads) {
  util::ThreadLimit limit(threads);
  const camera::AffineCamera cam = TestCamera(120, 90, 60.0);
  const GaussianModel model = RandomScene(4000, 3, 21, cam, 60.0, 0.4, 3.0);
  const RenderSettings settings = Settings(3, RasterKernel::kVectorized, 8, true);
  const LossWeights lw = RandomWeights(3, 90, 120, 22);
  RunResult r;
  RenderState state;
  r.out = RasterizeForward(model, cam, settings, &state);
  r.grads = GaussianGrads::ZerosLike(model);
  RasterizeBackward(
      model, cam, settings, state, {lw.w_features, lw.w_altitude, lw.w_opacity}, &r.grads, &r.cam);
  return r;
}

bool SameBytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void ExpectIdentical(const RunResult& a, const RunResult& b) {
  EXPECT_TRUE(SameBytes(a.out.features.data(), b.out.features.data()));
  EXPECT_TRUE(SameBytes(a.out.altitude_m.data(), b.out.altitude_m.data()));
  EXPECT_TRUE(SameBytes(a.out.opacity.data(), b.out.opacity.data()));
  EXPECT_TRUE(SameBytes(a.grads.dL_dmeans, b.grads.dL_dmeans));
  EXPECT_TRUE(SameBytes(a.grads.dL_dlog_scales, b.grads.dL_dlog_scales));
  EXPECT_TRUE(SameBytes(a.grads.dL_dquats, b.grads.dL_dquats));
  EXPECT_TRUE(SameBytes(a.grads.dL_dopacity_logits, b.grads.dL_dopacity_logits));
  EXPECT_TRUE(SameBytes(a.grads.dL_dfeatures, b.grads.dL_dfeatures));
  EXPECT_EQ(a.cam.dL_db_uv, b.cam.dL_db_uv);
}

TEST(Determinism, SameInputsGiveIdenticalBytesForAnyThreadCount) {
  const RunResult two_a = RunOnce(2), two_b = RunOnce(2), one = RunOnce(1);
  ExpectIdentical(two_a, two_b);
  ExpectIdentical(two_a, one);
}

// The sun render composites the altitude only: its altitude, opacity and gradients must be the
// full render's (given no feature gradient), for every kernel.
TEST(AltitudeOnly, SameAltitudeOpacityAndGradientsAsTheFullRender) {
  const camera::AffineCamera cam = TestCamera(72, 56, 30.0);
  const GaussianModel model = RandomScene(600, 3, 31, cam, 30.0, 0.4, 3.0);
  const LossWeights lw = RandomWeights(3, 56, 72, 32);
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    RenderSettings full = Settings(3, v.kernel, v.tile_size, v.tight);
    RenderSettings altitude = full;
    altitude.altitude_only = true;
    RenderState full_state, altitude_state;
    const RenderOutput a = RasterizeForward(model, cam, full, &full_state);
    const RenderOutput b = RasterizeForward(model, cam, altitude, &altitude_state);
    EXPECT_TRUE(b.features.empty());
    EXPECT_EQ(a.num_contributions, b.num_contributions);
    for (std::size_t i = 0; i < a.altitude_m.data().size(); ++i) {
      ASSERT_NEAR(a.altitude_m.data()[i], b.altitude_m.data()[i], 1e-5) << i;
      ASSERT_NEAR(a.opacity.data()[i], b.opacity.data()[i], 1e-6) << i;
    }
    GaussianGrads ga = GaussianGrads::ZerosLike(model), gb = GaussianGrads::ZerosLike(model);
    CameraGrads ca, cb;
    RasterizeBackward(model, cam, full, full_state, {{}, lw.w_altitude, lw.w_opacity}, &ga, &ca);
    RasterizeBackward(
        model, cam, altitude, altitude_state, {{}, lw.w_altitude, lw.w_opacity}, &gb, &cb);
    auto expect_close = [](const std::vector<float>& x, const std::vector<float>& y) {
      ASSERT_EQ(x.size(), y.size());
      for (std::size_t i = 0; i < x.size(); ++i) {
        ASSERT_NEAR(x[i], y[i], 1e-5 * std::max(1.0f, std::abs(x[i]))) << i;
      }
    };
    expect_close(ga.dL_dmeans, gb.dL_dmeans);
    expect_close(ga.dL_dlog_scales, gb.dL_dlog_scales);
    expect_close(ga.dL_dquats, gb.dL_dquats);
    expect_close(ga.dL_dopacity_logits, gb.dL_dopacity_logits);
    for (float f : gb.dL_dfeatures) ASSERT_EQ(f, 0.0f);
    EXPECT_NEAR(ca.dL_db_uv[0], cb.dL_db_uv[0], 1e-6 * std::max(1.0, std::abs(ca.dL_db_uv[0])));
    EXPECT_NEAR(ca.dL_db_uv[1], cb.dL_db_uv[1], 1e-6 * std::max(1.0, std::abs(ca.dL_db_uv[1])));
  }
}

// The densification statistics: one Gaussian in view gets |dL/d(u, v)| of its 2D mean, which
// is then the whole camera-offset gradient; one far outside the raster gets no visit.
TEST(ScreenGradientStats, AccumulateTheMeanGradientNormPerVisitedGaussian) {
  const int w = 16, h = 16;
  const double px_per_unit = 8.0;
  const camera::AffineCamera cam = TestCamera(w, h, px_per_unit);
  GaussianModel model = RandomScene(2, 3, 7, cam, px_per_unit, 1.5, 3.0);
  for (int a = 0; a < 2; ++a) model.means[a] = 0.1f;  // in view
  model.means[3] = 100.0f;                            // far outside
  const RenderSettings settings = Settings(3, RasterKernel::kVectorized, 8, true);
  const LossWeights lw = RandomWeights(3, h, w, 11);
  RenderState state;
  RasterizeForward(model, cam, settings, &state);
  GaussianGrads grads = GaussianGrads::ZerosLike(model);
  CameraGrads cam_grads;
  ScreenGradientStats stats{{0.5, 0.0}, {3, 0}};  // accumulates onto what is there
  for (int pass = 0; pass < 2; ++pass) {
    RasterizeBackward(model,
                      cam,
                      settings,
                      state,
                      {lw.w_features, lw.w_altitude, lw.w_opacity},
                      &grads,
                      pass == 0 ? &cam_grads : nullptr,
                      &stats);
  }
  const double norm = cam_grads.dL_db_uv.norm();
  ASSERT_GT(norm, 0.0);
  EXPECT_NEAR(stats.norm_sum[0], 0.5 + 2 * norm, 1e-9 * norm);
  EXPECT_EQ(stats.count[0], 5);
  EXPECT_EQ(stats.norm_sum[1], 0.0);
  EXPECT_EQ(stats.count[1], 0);
}

TEST(CropRaster, RendersTheWindowOfTheFullRaster) {
  // The sun render covers only the window the shadow lookup reads (train/appearance.h): a
  // render through camera::CropRaster must equal that window of the full render.
  const camera::AffineCamera cam = TestCamera(72, 56, 30.0);
  const GaussianModel model = RandomScene(600, 3, 41, cam, 30.0, 0.4, 3.0);
  const int x0 = 13, y0 = 9, w = 37, h = 29;
  const camera::AffineCamera crop = camera::CropRaster(cam, x0, y0, w, h);
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    const RenderSettings settings = Settings(3, v.kernel, v.tile_size, v.tight);
    RenderState full_state, crop_state;
    const RenderOutput full = RasterizeForward(model, cam, settings, &full_state);
    const RenderOutput part = RasterizeForward(model, crop, settings, &crop_state);
    ASSERT_EQ(part.altitude_m.width(), w);
    ASSERT_EQ(part.altitude_m.height(), h);
    double sum_opacity = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const std::size_t j = static_cast<std::size_t>(y0 + y) * cam.width + x0 + x;
        ASSERT_NEAR(part.altitude_m.data()[i], full.altitude_m.data()[j], 1e-4) << x << "," << y;
        ASSERT_NEAR(part.opacity.data()[i], full.opacity.data()[j], 1e-5) << x << "," << y;
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(part.features.plane(c)[i], full.features.plane(c)[j], 1e-5);
        sum_opacity += part.opacity.data()[i];
      }
    }
    EXPECT_GT(sum_opacity, 0.3 * w * h);  // the window is not empty
  }
}

TEST(Settings, RejectsBadValuesNamingTheField) {
  RenderSettings s = Settings(3, RasterKernel::kVectorized, 16, true);
  try {
    s.Check(3);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tile_size=16"), std::string::npos) << e.what();
  }
  s = Settings(3, RasterKernel::kScalar, 8, true);
  s.background.pop_back();
  EXPECT_THROW(s.Check(3), ConfigError);
}

}  // namespace
}  // namespace eogs::splat
