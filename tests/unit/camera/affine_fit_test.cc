#include "camera/affine_fit.h"

#include "jax_views.h"
#include "synthetic_rpc.h"
#include "test_support.h"

#include "camera/pixel_convention.h"
#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <iostream>

namespace eogs::camera {
namespace {

using testing::HasSubstr;

TEST(AffineFit, OptionsCheckNamesTheField) {
  AffineFitOptions options;
  EXPECT_NO_THROW(options.Check());
  options.num_heights = 1;
  try {
    options.Check();
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'affine_fit.num_heights' must be >= 2, got 1"));
  }
}

// An RPC whose polynomials are affine in (L, P, H) is reproduced by the fit up to the UTM
// projection's curvature over the small footprint, and the altitude row is exact.
TEST(AffineFit, SyntheticViewIsFittedAndAltitudeRowIsExact) {
  const RpcModel model(test::SyntheticRpc());
  const SceneFrame frame = BuildSceneFrame({RpcView{model, 1000, 1000}}, -20.0, 40.0);
  const AffineFit fit = FitAffineCamera(model, 1000, 1000, frame);
  EXPECT_EQ(fit.report.num_samples, 31 * 37 * 29);
  EXPECT_EQ(fit.report.num_check_samples, 30 * 36 * 28);
  EXPECT_EQ(fit.camera.width, 1000);
  EXPECT_EQ(fit.camera.height, 1000);
  const double s = frame.scale_m;
  EXPECT_LT(fit.camera.A.row(2).head<2>().norm(), 1e-9 * s);
  EXPECT_NEAR(fit.camera.A(2, 2), s, 1e-9 * s);
  EXPECT_NEAR(fit.camera.b(2), 0.0, 1e-9);
  EXPECT_LT(fit.report.max_altitude_error_m, 1e-9);
  // The synthetic RPC has quadratic/cubic terms, so the affine model is not exact, but close.
  EXPECT_GT(fit.report.max_px, 0.0);
  EXPECT_LT(fit.report.rms_px, 1.0);
  // The reported residual is what the camera does: recompute one sample by hand.
  const Eigen::Vector2d col_row(0.0, 0.0);
  const Eigen::Vector2d lon_lat = model.Localize(col_row, 40.0);
  const Eigen::Vector2d en = UtmProjection(frame.zone).UtmFromLonLat(lon_lat);
  const Eigen::Vector3d uva = fit.camera.Project(frame.WorldFromUtm({en(0), en(1), 40.0}));
  const double error_px = Eigen::Vector2d((PixelFromNormalized(uva(0), 1000) - col_row(0)),
                                          (PixelFromNormalized(uva(1), 1000) - col_row(1)))
                              .norm();
  EXPECT_LE(error_px, fit.report.max_px + 1e-9);
  EXPECT_NEAR(uva(2), 40.0, 1e-9);
}

TEST(AffineFit, Jax068AllViewsMeetTheResidualBudget) {
  EOGS_REQUIRE_JAX068();
  const std::vector<RpcView> views = test::JaxRpcViews();
  const SceneFrame frame = BuildSceneFrame(views, test::kJaxMinHeightM, test::kJaxMaxHeightM);
  double worst_rms = 0.0, worst_max = 0.0, worst_check_rms = 0.0, worst_check_max = 0.0;
  std::string worst_rms_view, worst_max_view;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::string& name = test::JaxViews()[i].name;
    const AffineFit fit = FitAffineCamera(views[i].rpc, views[i].width, views[i].height, frame);
    const AffineFitReport& r = fit.report;
    std::cout << "[ camera ] " << name << " affine fit: rms " << r.rms_px << " px, max " << r.max_px
              << " px; check grid rms " << r.check_rms_px << " px, max " << r.check_max_px
              << " px\n";
    EXPECT_LE(r.rms_px, 0.06) << name;
    EXPECT_LE(r.max_px, 0.25) << name;
    EXPECT_LE(r.check_rms_px, 0.06) << name;
    EXPECT_LE(r.check_max_px, 0.25) << name;
    // METHOD §1.3: A_3 = (0, 0, s), b_3 = 0 up to round-off.
    EXPECT_LT(fit.camera.A.row(2).head<2>().norm(), 1e-9 * frame.scale_m) << name;
    EXPECT_NEAR(fit.camera.A(2, 2), frame.scale_m, 1e-9 * frame.scale_m) << name;
    EXPECT_NEAR(fit.camera.b(2), 0.0, 1e-9) << name;
    if (r.rms_px > worst_rms) {
      worst_rms = r.rms_px;
      worst_rms_view = name;
    }
    if (r.max_px > worst_max) {
      worst_max = r.max_px;
      worst_max_view = name;
    }
    worst_check_rms = std::max(worst_check_rms, r.check_rms_px);
    worst_check_max = std::max(worst_check_max, r.check_max_px);
  }
  std::cout << "[ camera ] worst affine fit over " << views.size() << " views, heights ["
            << test::kJaxMinHeightM << ", " << test::kJaxMaxHeightM << "] m: rms " << worst_rms
            << " px (" << worst_rms_view << "), max " << worst_max << " px (" << worst_max_view
            << "); check grid rms " << worst_check_rms << " px, max " << worst_check_max << " px\n";
  RecordProperty("worst_rms_px", std::to_string(worst_rms));
  RecordProperty("worst_max_px", std::to_string(worst_max));
}

}  // namespace
}  // namespace eogs::camera
