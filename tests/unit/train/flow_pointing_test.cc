// Acceptance test of the flow pointing correction (issue 6): one JAX_068 view's RPC is moved
// by a known offset through SAMP_OFF / LINE_OFF (+2.5 px in columns, −1.5 px in rows), its
// affine camera is refitted, and the shift that training would estimate between the
// observation and a render through the moved camera must recover the offset within 0.2 px.
//
// The model is the observation itself back-projected onto a horizontal plane through the
// ORIGINAL camera (one flat Gaussian per pixel, coloured by the pixel, at 0 ± 2 cm), so it is
// aligned with the image and textured like it; it is rendered by the real rasterizer through both
// cameras.
#include "jax_manifest.h"
#include "test_support.h"

#include "camera/affine_fit.h"
#include "camera/pixel_convention.h"
#include "camera/scene_frame.h"
#include "flow/image_shift.h"
#include "io/dataset_json.h"
#include "io/raster_io.h"
#include "splat/gaussian_model.h"
#include "splat/rasterizer.h"

#include <Eigen/Dense>
#include <gdal.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>

namespace eogs::train {
namespace {

constexpr int kCrop = 256;
constexpr int kMargin = 12;  // model pixels beyond the window, so the moved view sees no hole

TEST(FlowPointing, RecoversAKnownRpcOffsetOfOneView) {
  EOGS_REQUIRE_JAX068();
  const auto dir = test::Jax068Dir();
  const io::DatasetJson meta =
      io::ReadDatasetJson((dir / "rpc_ba" / "JAX_068_002_RGB.json").string());
  const camera::RpcModel rpc(*meta.rpc);
  const camera::SceneFrame frame =
      camera::BuildSceneFrame({camera::RpcView{rpc, meta.width, meta.height}},
                              testing::kJaxMinHeightM,
                              testing::kJaxMaxHeightM);
  camera::RpcCoefficients moved_coefficients = *meta.rpc;
  moved_coefficients.samp_off += 2.5;  // every projection 2.5 px further right
  moved_coefficients.line_off -= 1.5;  // and 1.5 px higher
  const camera::RpcModel moved_rpc(moved_coefficients);
  const int col0 = meta.width / 2 - kCrop / 2, row0 = meta.height / 2 - kCrop / 2;
  const camera::AffineCamera original =
      testing::CropCamera(camera::FitAffineCamera(rpc, meta.width, meta.height, frame).camera,
                          col0,
                          row0,
                          kCrop,
                          kCrop);
  const camera::AffineCamera moved =
      testing::CropCamera(camera::FitAffineCamera(moved_rpc, meta.width, meta.height, frame).camera,
                          col0,
                          row0,
                          kCrop,
                          kCrop);
  // The refit moved the affine offset by exactly the RPC offset: Δb = 2·Δpx / size.
  EXPECT_NEAR((moved.b[0] - original.b[0]) * kCrop / 2, 2.5, 1e-3);
  EXPECT_NEAR((moved.b[1] - original.b[1]) * kCrop / 2, -1.5, 1e-3);

  GDALAllRegister();
  const io::GeoRaster image = io::ReadGeoRaster(io::FindImageForDatasetJson(meta));
  util::ImageF observation(3, kCrop, kCrop);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < kCrop; ++y)
      for (int x = 0; x < kCrop; ++x)
        observation.at(c, y, x) = image.data.at(c, row0 + y, col0 + x) / 255.0f;

  // Back-projection of pixel (x, y) of the window onto the plane z = 0 (0 m, about JAX_068's
  // roof level band): solve A[0:2, 0:2]·(X, Y) = (u, v) − b[0:2].
  const Eigen::Matrix2d a2 = original.A.topLeftCorner<2, 2>();
  const Eigen::PartialPivLU<Eigen::Matrix2d> lu(a2);
  auto ground = [&](double x, double y) {
    const Eigen::Vector2d uv(camera::NormalizedFromPixel(x, kCrop),
                             camera::NormalizedFromPixel(y, kCrop));
    return Eigen::Vector2d(lu.solve(uv - original.b.head<2>()));
  };
  const double spacing = (ground(1, 0) - ground(0, 0)).norm();
  const int side = kCrop + 2 * kMargin;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  splat::GaussianModel model;
  model.Resize(static_cast<std::size_t>(side) * side, 3);
  for (int j = 0; j < side; ++j) {
    for (int i = 0; i < side; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * side + i;
      const int x = i - kMargin, y = j - kMargin;
      const Eigen::Vector2d g = ground(x, y);
      model.means[3 * k] = static_cast<float>(g[0]);
      model.means[3 * k + 1] = static_cast<float>(g[1]);
      // Random altitudes within ±2 cm randomise the compositing order of the overlapping
      // Gaussians; with one common altitude the fixed tie order would favour one side and
      // displace the rendered texture by a fraction of a pixel.
      model.means[3 * k + 2] = static_cast<float>(jitter(rng) / frame.scale_m);
      for (int a = 0; a < 2; ++a) model.log_scales[3 * k + a] = std::log(0.6f * spacing);
      model.log_scales[3 * k + 2] = std::log(0.05f * spacing);
      model.opacity_logits[k] = 6.0f;
      for (int c = 0; c < 3; ++c)
        model.features[3 * k + c] = static_cast<float>(
            splat::ColourToFeature(image.data.at(c, row0 + y, col0 + x) / 255.0));
    }
  }
  splat::RenderSettings settings;
  settings.background = {0.0f, 0.0f, 0.0f};
  splat::RenderState state;
  const util::ImageF render_original =
      splat::RasterizeForward(model, original, settings, &state).features;
  const util::ImageF render_moved =
      splat::RasterizeForward(model, moved, settings, &state).features;

  for (const auto& [e, name] : {std::pair{flow::ShiftEstimator::kDis, "dis"},
                                std::pair{flow::ShiftEstimator::kPhaseCorrelate, "phase_correlate"},
                                std::pair{flow::ShiftEstimator::kEcc, "ecc"}}) {
    flow::ShiftOptions o;
    o.estimator = e;
    const flow::ImageShift aligned = flow::EstimateImageShift(observation, render_original, o);
    EXPECT_NEAR(aligned.dx_px, 0.0, 0.2);
    EXPECT_NEAR(aligned.dy_px, 0.0, 0.2);
    const flow::ImageShift shift = flow::EstimateImageShift(observation, render_moved, o);
    RecordProperty(std::string(name) + "_aligned_px",
                   std::to_string(aligned.dx_px) + " " + std::to_string(aligned.dy_px));
    RecordProperty(std::string(name) + "_moved_px",
                   std::to_string(shift.dx_px) + " " + std::to_string(shift.dy_px));
    EXPECT_TRUE(shift.accepted);
    EXPECT_NEAR(shift.dx_px, 2.5, 0.2) << name;
    EXPECT_NEAR(shift.dy_px, -1.5, 0.2) << name;
    // The warp the training applies then aligns the render with the observation.
    const util::ImageF warped = flow::ApplyImageShift(render_moved, shift.dx_px, shift.dy_px);
    const flow::ImageShift residual = flow::EstimateImageShift(observation, warped, o);
    EXPECT_NEAR(residual.dx_px, 0.0, 0.2);
    EXPECT_NEAR(residual.dy_px, 0.0, 0.2);
  }
}

}  // namespace
}  // namespace eogs::train
