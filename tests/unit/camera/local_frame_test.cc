#include "camera/local_frame.h"

#include "util/error.h"

#include <GeographicLib/UTMUPS.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace eogs::camera {
namespace {

using testing::HasSubstr;

TEST(LocalFrame, Jax068IsZone17North) {
  const UtmZone zone = UtmZoneOf(-81.6638, 30.3488);
  EXPECT_EQ(zone.zone, 17);
  EXPECT_TRUE(zone.north);
  EXPECT_EQ(zone.Epsg(), 32617);
  EXPECT_EQ(zone.Name(), "17N");
}

TEST(LocalFrame, SouthernHemisphereAndNorwayException) {
  const UtmZone brasilia = UtmZoneOf(-47.88, -15.79);
  EXPECT_EQ(brasilia.zone, 23);
  EXPECT_FALSE(brasilia.north);
  EXPECT_EQ(brasilia.Epsg(), 32723);
  EXPECT_EQ(UtmZoneOf(5.0, 60.0).zone, 32);  // 31V widened to 32V over south-west Norway
}

TEST(LocalFrame, PolarAndNonFiniteInputAreRejected) {
  try {
    UtmZoneOf(10.0, 85.0);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("lat_deg=85"));
  }
  EXPECT_THROW(UtmZoneOf(std::nan(""), 30.0), InputError);
}

// PROJ (EPSG:4326 -> EPSG:326xx) against GeographicLib's own Transverse Mercator (UTMUPS).
TEST(LocalFrame, ProjAgreesWithGeographicLibToBelowAMillimetre) {
  struct Case {
    double lon_deg, lat_deg;
  };
  for (const Case& c : {Case{-81.6638, 30.3488}, Case{-83.9, 24.1}, Case{-78.1, 37.0}}) {
    const UtmZone zone{17, true};
    const UtmProjection projection(zone);
    for (int i = -2; i <= 2; ++i) {
      for (int j = -2; j <= 2; ++j) {
        const double lon = c.lon_deg + 0.01 * i, lat = c.lat_deg + 0.01 * j;
        const Eigen::Vector2d proj = projection.UtmFromLonLat({lon, lat});
        double x = 0, y = 0, gamma = 0, k = 0;
        int geographiclib_zone = 0;
        bool north = false;
        GeographicLib::UTMUPS::Forward(lat, lon, geographiclib_zone, north, x, y, gamma, k, 17);
        EXPECT_LT((proj - Eigen::Vector2d(x, y)).norm(), 1e-3) << lon << " " << lat;
        const Eigen::Vector2d back = projection.LonLatFromUtm(proj);
        EXPECT_NEAR(back(0), lon, 1e-10);
        EXPECT_NEAR(back(1), lat, 1e-10);
      }
    }
  }
  // Southern hemisphere: false northing 10 000 km.
  const UtmProjection south(UtmZone{23, false});
  const Eigen::Vector2d proj = south.UtmFromLonLat({-47.88, -15.79});
  double x = 0, y = 0, gamma = 0, k = 0;
  int zone = 0;
  bool north = true;
  GeographicLib::UTMUPS::Forward(-15.79, -47.88, zone, north, x, y, gamma, k, 23);
  EXPECT_FALSE(north);
  EXPECT_LT((proj - Eigen::Vector2d(x, y)).norm(), 1e-3);
}

TEST(LocalFrame, BatchedEqualsPointwiseAndWorksFromSeveralThreads) {
  const UtmProjection projection(UtmZone{17, true});
  Eigen::Matrix2Xd points(2, 100);
  for (int k = 0; k < 100; ++k) points.col(k) << -81.7 + 0.001 * k, 30.3 + 0.0005 * k;
  Eigen::Matrix2Xd batched = points;
  projection.UtmFromLonLatInPlace(&batched);
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(batched.col(k), projection.UtmFromLonLat(points.col(k)));
  }
  std::vector<Eigen::Matrix2Xd> results(4, points);
  std::vector<std::thread> threads;
  for (auto& result : results) {
    threads.emplace_back([&projection, &result] { projection.UtmFromLonLatInPlace(&result); });
  }
  for (auto& thread : threads) thread.join();
  for (const auto& result : results) EXPECT_EQ(result, batched);
  Eigen::Matrix2Xd inverse = batched;
  projection.LonLatFromUtmInPlace(&inverse);
  EXPECT_LT((inverse - points).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(LocalFrame, ProjFailureOnAPointIsANumericError) {
  const UtmProjection projection(UtmZone{17, true});
  Eigen::Matrix2Xd points(2, 2);
  points << -81.0, std::nan(""), 30.0, 30.0;
  EXPECT_THROW(projection.UtmFromLonLatInPlace(&points), NumericError);
}

}  // namespace
}  // namespace eogs::camera
