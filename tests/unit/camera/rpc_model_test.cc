#include "camera/rpc_model.h"

#include "jax_views.h"
#include "synthetic_rpc.h"
#include "test_support.h"

#include "camera/pixel_convention.h"
#include "util/error.h"

#include <gdal_alg.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

namespace eogs::camera {
namespace {

using testing::HasSubstr;

// Central finite differences of Project at x with steps (deg, deg, m).
Eigen::Matrix<double, 2, 3> NumericJacobian(const RpcModel& model, const Eigen::Vector3d& x) {
  const Eigen::Vector3d steps(1e-7, 1e-7, 1e-3);
  Eigen::Matrix<double, 2, 3> jacobian;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d plus = x, minus = x;
    plus(j) += steps(j);
    minus(j) -= steps(j);
    jacobian.col(j) = (model.Project(plus) - model.Project(minus)) / (2.0 * steps(j));
  }
  return jacobian;
}

TEST(RpcModel, OffsetsMapToOffsetsWhenPolynomialsAreIdentity) {
  RpcCoefficients rpc = test::SyntheticRpc();
  rpc.samp_num.fill(0.0);
  rpc.line_num.fill(0.0);
  rpc.samp_den.fill(0.0);
  rpc.line_den.fill(0.0);
  rpc.samp_num[1] = 1.0;  // S = L
  rpc.line_num[2] = 1.0;  // R = P
  rpc.samp_den[0] = rpc.line_den[0] = 1.0;
  const RpcModel model(rpc);
  const Eigen::Vector2d at_offset = model.Project({rpc.long_off, rpc.lat_off, 0.0});
  EXPECT_NEAR(at_offset(0), rpc.samp_off, 1e-9);
  EXPECT_NEAR(at_offset(1), rpc.line_off, 1e-9);
  // One LONG_SCALE east is one SAMP_SCALE to the right.
  const Eigen::Vector2d east = model.Project({rpc.long_off + rpc.long_scale, rpc.lat_off, 0.0});
  EXPECT_NEAR(east(0), rpc.samp_off + rpc.samp_scale, 1e-9);
  EXPECT_NEAR(east(1), rpc.line_off, 1e-9);
}

TEST(RpcModel, EveryTermIsInRpc00bOrder) {
  // One coefficient at a time: the samp numerator's term k must equal the k-th RPC00B monomial.
  const double l = 0.3, p = -0.2, h = 0.5;
  const double monomials[20] = {1,         l,         p,         h,         l * p,
                                l * h,     p * h,     l * l,     p * p,     h * h,
                                p * l * h, l * l * l, l * p * p, l * h * h, l * l * p,
                                p * p * p, p * h * h, l * l * h, p * p * h, h * h * h};
  RpcCoefficients rpc = test::SyntheticRpc();
  rpc.samp_den.fill(0.0);
  rpc.samp_den[0] = 1.0;
  const Eigen::Vector3d x(rpc.long_off + l * rpc.long_scale,
                          rpc.lat_off + p * rpc.lat_scale,
                          rpc.height_off + h * rpc.height_scale);
  for (int k = 0; k < 20; ++k) {
    rpc.samp_num.fill(0.0);
    rpc.samp_num[k] = 1.0;
    const double col = RpcModel(rpc).Project(x)(0);
    EXPECT_NEAR((col - rpc.samp_off) / rpc.samp_scale, monomials[k], 1e-12) << "term " << k;
  }
}

TEST(RpcModel, JacobianMatchesCentralDifferences) {
  const RpcModel model(test::SyntheticRpc());
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(-81.66, 30.35, 10.0),
                                   Eigen::Vector3d(-81.663, 30.346, -150.0),
                                   Eigen::Vector3d(-81.654, 30.357, 420.0)}) {
    const Eigen::Matrix<double, 2, 3> analytic = model.ProjectJacobian(x);
    const Eigen::Matrix<double, 2, 3> numeric = NumericJacobian(model, x);
    for (int j = 0; j < 3; ++j) {
      EXPECT_LT((analytic.col(j) - numeric.col(j)).norm(), 1e-6 * numeric.col(j).norm() + 1e-9)
          << "column " << j << " at " << x.transpose() << "\nanalytic\n"
          << analytic << "\nnumeric\n"
          << numeric;
    }
    Eigen::Matrix<double, 2, 3> combined;
    EXPECT_EQ(model.ProjectWithJacobian(x, &combined), model.Project(x));
    EXPECT_EQ(combined, analytic);
  }
}

TEST(RpcModel, JacobianMatchesCentralDifferencesOnJaxViews) {
  EOGS_REQUIRE_JAX068();
  for (const test::JaxView& view : test::JaxViews()) {
    const RpcModel model(view.rpc);
    const Eigen::Vector2d lon_lat = model.Localize({0.5 * view.width, 0.5 * view.height}, 5.0);
    const Eigen::Vector3d x(lon_lat(0), lon_lat(1), 5.0);
    const Eigen::Matrix<double, 2, 3> analytic = model.ProjectJacobian(x);
    const Eigen::Matrix<double, 2, 3> numeric = NumericJacobian(model, x);
    for (int j = 0; j < 3; ++j) {
      EXPECT_LT((analytic.col(j) - numeric.col(j)).norm(), 1e-6 * numeric.col(j).norm())
          << view.name << " column " << j;
    }
  }
}

TEST(RpcModel, NewtonLocalisationConvergesInsideAndFarOutsideTheImage) {
  const RpcModel model(test::SyntheticRpc());
  for (const Eigen::Vector2d& col_row : {Eigen::Vector2d(500, 500),
                                         Eigen::Vector2d(0, 0),
                                         Eigen::Vector2d(999, 999),
                                         Eigen::Vector2d(-1500, 2500)}) {
    for (const double h_m : {-200.0, 0.0, 800.0}) {
      const Eigen::Vector2d lon_lat = model.Localize(col_row, h_m);
      const Eigen::Vector2d back = model.Project({lon_lat(0), lon_lat(1), h_m});
      EXPECT_LT((back - col_row).norm(), RpcModel::kLocalizeTolerancePx)
          << col_row.transpose() << " h=" << h_m;
      // A warm start elsewhere converges to the same point.
      const Eigen::Vector2d warm =
          model.Localize(col_row, h_m, lon_lat + Eigen::Vector2d(1e-3, -1e-3));
      EXPECT_LT((warm - lon_lat).norm(), 1e-10);
    }
  }
}

TEST(RpcModel, LocalisationOfANonFinitePixelThrowsNumericError) {
  const RpcModel model(test::SyntheticRpc());
  try {
    model.Localize({std::numeric_limits<double>::quiet_NaN(), 10.0}, 0.0);
    FAIL() << "no throw";
  } catch (const NumericError& e) {
    EXPECT_THAT(e.what(), HasSubstr("did not converge"));
    EXPECT_THAT(e.what(), HasSubstr("h_m=0"));
  }
}

TEST(RpcModel, ValidateRpcAcceptsValidCoefficients) {
  EXPECT_EQ(ValidateRpc(test::SyntheticRpc()), "");
}

TEST(RpcModel, ValidateRpcNamesTheOffendingField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  RpcCoefficients rpc = test::SyntheticRpc();
  rpc.line_num[3] = nan;
  EXPECT_THAT(ValidateRpc(rpc), HasSubstr("LINE_NUM_COEFF_4=nan (expected a finite number)"));

  rpc = test::SyntheticRpc();
  rpc.samp_den[19] = -inf;
  EXPECT_THAT(ValidateRpc(rpc), HasSubstr("SAMP_DEN_COEFF_20=-inf"));

  rpc = test::SyntheticRpc();
  rpc.samp_off = inf;
  EXPECT_THAT(ValidateRpc(rpc), HasSubstr("SAMP_OFF=inf (expected a finite number)"));

  rpc = test::SyntheticRpc();
  rpc.lat_scale = 0.0;
  EXPECT_THAT(ValidateRpc(rpc), HasSubstr("LAT_SCALE=0 (expected a finite non-zero scale)"));

  rpc = test::SyntheticRpc();
  rpc.height_scale = nan;
  EXPECT_THAT(ValidateRpc(rpc), HasSubstr("HEIGHT_SCALE=nan"));

  rpc = test::SyntheticRpc();
  rpc.line_den.fill(0.0);
  EXPECT_THAT(ValidateRpc(rpc), HasSubstr("LINE_DEN_COEFF=0 (expected a non-zero denominator"));

  rpc = test::SyntheticRpc();
  rpc.min_long = nan;  // the validity box is optional
  EXPECT_EQ(ValidateRpc(rpc), "");
}

TEST(RpcModel, ConstructorThrowsInputErrorWithTheField) {
  RpcCoefficients rpc = test::SyntheticRpc();
  rpc.long_scale = 0.0;
  try {
    const RpcModel model(rpc);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("LONG_SCALE=0"));
  }
}

// A 3D grid covering each view: a 7 x 7 pixel grid (corners and interior) localised at heights
// in [-30, 40] m, then projected by our model and by GDAL's RPC transformer.
TEST(RpcModel, ProjectionAgreesWithGdalRpcTransformerOnAllJaxViews) {
  EOGS_REQUIRE_JAX068();
  ASSERT_EQ(test::JaxViews().size(), 19u);
  double max_gdal_error_px = 0.0, max_roundtrip_px = 0.0;
  std::string worst_view;
  int num_points = 0;
  for (const test::JaxView& view : test::JaxViews()) {
    const RpcModel model(view.rpc);
    void* transformer = GDALCreateRPCTransformerV2(&view.gdal_rpc, FALSE, 0.0, nullptr);
    ASSERT_NE(transformer, nullptr) << view.name;
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        for (const double h_m : {-30.0, -12.5, 0.0, 17.5, 40.0}) {
          const Eigen::Vector2d col_row((view.width - 1.0) * i / 6.0,
                                        (view.height - 1.0) * j / 6.0);
          const Eigen::Vector2d lon_lat = model.Localize(col_row, h_m);
          const Eigen::Vector2d ours = model.Project({lon_lat(0), lon_lat(1), h_m});
          max_roundtrip_px = std::max(max_roundtrip_px, (ours - col_row).norm());
          double x = lon_lat(0), y = lon_lat(1), z = h_m;
          int success = 0;
          // bDstToSrc = TRUE: geodetic (dst) -> pixel/line (src), direct polynomial evaluation.
          ASSERT_TRUE(GDALRPCTransform(transformer, TRUE, 1, &x, &y, &z, &success));
          ASSERT_TRUE(success);
          const Eigen::Vector2d gdal_in_rpc(RpcFromGdalPixel(x), RpcFromGdalPixel(y));
          const double error_px = (gdal_in_rpc - ours).norm();
          if (error_px > max_gdal_error_px) {
            max_gdal_error_px = error_px;
            worst_view = view.name;
          }
          ++num_points;
        }
      }
    }
    GDALDestroyRPCTransformer(transformer);
  }
  std::cout << "[ camera ] GDAL RPC transformer vs ours over " << num_points
            << " points: max |gdal - 0.5 - ours| = " << max_gdal_error_px << " px (" << worst_view
            << "); localise->project max = " << max_roundtrip_px << " px\n";
  testing::Test::RecordProperty("max_gdal_error_px", std::to_string(max_gdal_error_px));
  EXPECT_LT(max_gdal_error_px, 1e-3);
  EXPECT_LT(max_roundtrip_px, 1e-3);
}

}  // namespace
}  // namespace eogs::camera
