// Known-answer tests of the synthetic scene generator: camera model, RPC fit residual, the
// rendered corner marker against the fitted RPC (with and without pointing error), written files
// as eogs reads them, determinism, and option validation.
#include "test_support.h"

#include "camera/local_frame.h"
#include "camera/rpc_model.h"
#include "io/raster_io.h"
#include "io/rpc_io.h"
#include "io/sun_io.h"
#include "synth/pushbroom_camera.h"
#include "synth/rpc_fit.h"
#include "synth/scene.h"
#include "synth/synthetic_dataset.h"
#include "util/error.h"

#include <gdal.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace eogs::synth {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A small scene: 64 m, 2 m marker border... low buildings so no shadow reaches the marker.
SynthOptions SmallOptions() {
  SynthOptions o;
  o.scene.size_m = 64;
  o.scene.marker_size_m = 8;
  o.scene.max_building_height_m = 6;
  o.scene.domain_margin_m = 40;
  o.num_views = 3;
  o.gsd_m = 0.5;
  o.supersampling = 3;
  o.seed = 7;
  return o;
}

const SyntheticDataset& SmallDataset() {
  static const SyntheticDataset dataset = [] {
    SynthOptions o = SmallOptions();
    o.pointing_error_px = 2.0;
    return GenerateSyntheticDataset(o, nullptr);
  }();
  return dataset;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(PushbroomCameraTest, ProjectInvertsTheLineOfSight) {
  ViewGeometry g;
  g.off_nadir_deg = 30;
  g.satellite_azimuth_deg = 250;
  PushbroomCamera cam = MakePushbroomCamera(g);
  // Range from the satellite to the scene: about 740 km at 30 deg off-nadir from 617 km.
  EXPECT_NEAR(cam.satellite_enu_m.norm(), 7.4e5, 2e4);
  EXPECT_NEAR(cam.incidence_deg, 33.4, 0.3);
  for (const auto& [c, r] : {std::pair{12.25, -40.5}, std::pair{-300.0, 210.75}}) {
    Eigen::Vector3d o, d;
    cam.Ray(c, r, &o, &d);
    const Eigen::Vector2d p = cam.Project(o + 7.3e5 * d);
    EXPECT_NEAR(p.x(), c, 1e-6);
    EXPECT_NEAR(p.y(), r, 1e-6);
  }
}

TEST(SceneTest, HasBuildingsTreesAndAFlatMarker) {
  SceneOptions o;
  o.size_m = 96;
  o.seed = 3;
  const Scene a = GenerateScene(o), b = GenerateScene(o);
  EXPECT_EQ(a.height_m.data(), b.height_m.data());
  EXPECT_EQ(a.albedo.data(), b.albedo.data());
  EXPECT_GT(a.num_buildings, 3);
  EXPECT_GT(a.num_trees, 3);
  // The first building is the tallest: ground ~-25 m + 40 m.
  EXPECT_NEAR(a.max_height_m, o.ground_height_m + o.max_building_height_m, 2.0);
  const CornerMarker& m = a.marker;
  EXPECT_NEAR(m.east_m - m.west_m, o.marker_size_m, 1e-9);
  EXPECT_DOUBLE_EQ(std::fmod(m.west_m - a.west_m, a.cell_m), 0.0);  // on a cell boundary
  const double c = a.ColOfEasting(0.5 * (m.west_m + m.east_m));
  const double r = a.RowOfNorthing(0.5 * (m.south_m + m.north_m));
  for (double d : {-20.0, 0.0, 20.0}) {
    EXPECT_FLOAT_EQ(a.HeightAt(c + d, r - d), m.height_m);
  }
  o.seed = 4;
  EXPECT_NE(GenerateScene(o).height_m.data(), a.height_m.data());
}

// The building cover the generator reports is the class raster's, and it approaches the target
// (roads, a lot, the marker and the 2 m spacing keep it below); 0 builds nothing.
TEST(SceneTest, BuildingCoverFollowsTheOptionAndMatchesTheClassRaster) {
  SceneOptions o;
  o.size_m = 128;
  o.seed = 5;
  for (double cover : {0.0, 0.15, 0.35}) {
    SCOPED_TRACE(cover);
    o.building_cover = cover;
    const Scene s = GenerateScene(o);
    const int margin = static_cast<int>(std::lround(o.domain_margin_m / o.cell_m));
    const int n = static_cast<int>(std::lround(o.size_m / o.cell_m));
    long buildings = 0;
    for (int row = margin; row < margin + n; ++row)
      for (int col = margin; col < margin + n; ++col)
        buildings += s.class_code.at(0, row, col) == kClassBuilding;
    EXPECT_DOUBLE_EQ(s.building_fraction, static_cast<double>(buildings) / (double(n) * n));
    if (cover == 0) {
      EXPECT_EQ(s.num_buildings, 0);
    } else {
      EXPECT_GT(s.building_fraction, 0.6 * cover);
      EXPECT_LT(s.building_fraction, cover + 0.03);  // one building past the target at most
    }
  }
  o.building_cover = 0.7;
  EXPECT_THROW(GenerateScene(o), ConfigError);
}

TEST(RpcFitTest, ResidualOnAnIndependentGridIsBelowAHundredthOfAPixel) {
  for (const SyntheticView& v : SmallDataset().views) {
    SCOPED_TRACE(v.name);
    EXPECT_LT(v.rpc_fit.check_max_px, 0.01);
    EXPECT_LT(v.rpc_fit.fit_max_px, 0.01);
    EXPECT_GT(v.rpc_fit.check_points, 1000);
    // The TRE's formats: integer pixel/height offsets, 1e-4 degree offsets.
    EXPECT_DOUBLE_EQ(v.rpc.line_off, std::round(v.rpc.line_off));
    EXPECT_NEAR(v.rpc.lat_off * 1e4, std::round(v.rpc.lat_off * 1e4), 1e-6);
  }
}

// Subpixel position of an edge crossing a 1D profile f[0..n) (normalised 0 dark .. 1 bright),
// first sample at pixel `first`: the area method, exact for any symmetric blur of a step.
double EdgeFromProfile(const std::vector<double>& f, int first) {
  double sum = 0;
  for (double v : f) sum += v;
  const int last = first + static_cast<int>(f.size()) - 1;
  return f.back() > f.front() ? last + 0.5 - sum : first - 0.5 + sum;
}

struct EdgeErrors {
  double mean = 0, max_abs = 0;
  int samples = 0;
};

// Measures the 4 edges of the bright marker square in view `v` against the lines through the
// corners projected with the RPC, shifted by `shift` (the pointing error the test assumes).
EdgeErrors MeasureMarker(const SyntheticDataset& ds,
                         const SyntheticView& v,
                         const Eigen::Vector2d& shift) {
  const camera::UtmProjection utm({ds.options.scene.utm_zone, ds.options.scene.utm_north});
  const camera::RpcModel rpc(v.rpc);
  const CornerMarker& m = ds.scene.marker;
  auto pixel = [&](double e, double n) {
    const Eigen::Vector2d ll = utm.LonLatFromUtm({e, n});
    return Eigen::Vector2d(rpc.Project({ll.x(), ll.y(), m.height_m}) + shift);
  };
  const util::Image<std::uint16_t>& im = v.image.pan;
  auto at = [&](int c, int r) { return static_cast<double>(im.at(0, r, c)); };
  // Levels: the square's centre and the middle of the dark border (8 points).
  const double cx = 0.5 * (m.west_m + m.east_m), cy = 0.5 * (m.south_m + m.north_m);
  const double half = 0.5 * (m.east_m - m.west_m);
  double bright = 0, dark = 0;
  int nb = 0, nd = 0;
  for (double dx = -0.4; dx <= 0.41; dx += 0.2)
    for (double dy = -0.4; dy <= 0.41; dy += 0.2) {
      const Eigen::Vector2d p = pixel(cx + dx * half, cy + dy * half);
      bright += at(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
      ++nb;
    }
  for (int k = 0; k < 8; ++k) {
    const double a = k * 3.14159265358979 / 4;
    const double s = 1.5 / std::max(std::abs(std::cos(a)), std::abs(std::sin(a)));
    const Eigen::Vector2d p = pixel(cx + s * half * std::cos(a), cy + s * half * std::sin(a));
    dark += at(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
    ++nd;
  }
  bright /= nb;
  dark /= nd;
  EXPECT_GT(bright - dark, 800) << "marker contrast (shadowed?)";
  const Eigen::Vector2d nw = pixel(m.west_m, m.north_m), ne = pixel(m.east_m, m.north_m);
  const Eigen::Vector2d se = pixel(m.east_m, m.south_m), sw = pixel(m.west_m, m.south_m);
  EdgeErrors out;
  double sum = 0;
  const int w = 4;  // profile half width, px (inside the border and the square)
  // Near-vertical edges along rows, near-horizontal ones along columns.
  for (const auto& [a, b, along_rows] : {std::tuple{nw, sw, true},
                                         std::tuple{ne, se, true},
                                         std::tuple{nw, ne, false},
                                         std::tuple{sw, se, false}}) {
    const double t0 = along_rows ? std::min(a.y(), b.y()) : std::min(a.x(), b.x());
    const double t1 = along_rows ? std::max(a.y(), b.y()) : std::max(a.x(), b.x());
    for (int t = static_cast<int>(std::ceil(t0 + 0.3 * (t1 - t0)));
         t <= static_cast<int>(std::floor(t0 + 0.7 * (t1 - t0)));
         ++t) {
      const double u = along_rows ? (t - a.y()) / (b.y() - a.y()) : (t - a.x()) / (b.x() - a.x());
      const double expected =
          along_rows ? a.x() + u * (b.x() - a.x()) : a.y() + u * (b.y() - a.y());
      const int first = static_cast<int>(std::lround(expected)) - w;
      std::vector<double> f;
      for (int i = first; i <= first + 2 * w; ++i)
        f.push_back(((along_rows ? at(i, t) : at(t, i)) - dark) / (bright - dark));
      const double error = EdgeFromProfile(f, first) - expected;
      sum += error;
      out.max_abs = std::max(out.max_abs, std::abs(error));
      ++out.samples;
    }
  }
  out.mean = sum / std::max(1, out.samples);
  return out;
}

TEST(SynthMarkerTest, RenderedEdgesLandOnTheRpcProjectionWithinATenthOfAPixel) {
  const SyntheticDataset& ds = SmallDataset();
  ASSERT_EQ(ds.views.size(), 3u);
  // View 0 is the reference (no pointing error); the others are shifted by up to 2 px.
  EXPECT_EQ(ds.views[0].pointing_col_px, 0.0);
  EXPECT_GT(std::hypot(ds.views[1].pointing_col_px, ds.views[1].pointing_row_px), 0.3);
  for (const SyntheticView& v : ds.views) {
    SCOPED_TRACE(v.name);
    const Eigen::Vector2d shift(v.pointing_col_px, v.pointing_row_px);
    const EdgeErrors e = MeasureMarker(ds, v, shift);
    std::printf("%s: pointing (%.3f, %.3f) px, %d edge samples, mean %+.4f px, max %.4f px\n",
                v.name.c_str(),
                shift.x(),
                shift.y(),
                e.samples,
                e.mean,
                e.max_abs);
    EXPECT_GT(e.samples, 12);
    EXPECT_LT(std::abs(e.mean), 0.1) << "mean edge offset, px";
    EXPECT_LT(e.max_abs, 0.3) << "single-row edge offset (noise), px";
    // The shift is really in the image: ignoring it misplaces the edges.
    if (shift.norm() > 0.3) {
      EXPECT_GT(MeasureMarker(ds, v, Eigen::Vector2d::Zero()).max_abs, 0.2);
    }
  }
}

TEST(SynthOptionsTest, RejectsBadValuesNamingTheField) {
  SynthOptions o = SmallOptions();
  o.num_views = 0;
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("views=0"));
  }
  o = SmallOptions();
  o.gsd_m = 0;
  EXPECT_THROW(o.Check(), ConfigError);
  o = SmallOptions();
  o.truth_gsd_m = 0.7;  // does not divide 64 m
  EXPECT_THROW(o.Check(), ConfigError);
}

TEST(SynthWriteTest, FilesReadLikeRealDataAndTheSameSeedGivesTheSameBytes) {
  GDALAllRegister();
  SynthOptions o = SmallOptions();
  o.num_views = 2;
  o.supersampling = 1;
  o.geotiff = true;
  o.pointing_error_px = 1.5;
  const SyntheticDataset a = GenerateSyntheticDataset(o, nullptr);
  test::TempDir dir1, dir2;
  WriteSyntheticDataset(a, dir1.path().string());
  WriteSyntheticDataset(GenerateSyntheticDataset(o, nullptr), dir2.path().string());
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir1.path())) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const fs::path rel = fs::relative(entry.path(), dir1.path());
    EXPECT_EQ(ReadBytes(entry.path()), ReadBytes(dir2.path() / rel)) << rel;
    EXPECT_EQ(rel.string().find(".tmp"), std::string::npos) << rel;
  }
  // 2 x (ntf, IMD, tif, json) + DSM tif/txt, CLS, tree mask, truth JSON + train/test.
  EXPECT_EQ(files, 2 * 4 + 5 + 2);

  const SyntheticView& v = a.views[1];
  const std::string ntf = (dir1.path() / "images" / (v.name + ".ntf")).string();
  const auto reading = io::ReadRasterRpc(ntf);
  ASSERT_TRUE(reading.has_value());
  EXPECT_EQ(reading->source, io::kRpcSourceNitfTre);
  EXPECT_DOUBLE_EQ(reading->coefficients.line_off, v.rpc.line_off);
  EXPECT_DOUBLE_EQ(reading->coefficients.lat_scale, v.rpc.lat_scale);
  for (int k = 0; k < 20; ++k) {
    EXPECT_NEAR(reading->coefficients.samp_num[k],
                v.rpc.samp_num[k],
                1e-12 + 1e-9 * std::abs(v.rpc.samp_num[k]));
    EXPECT_NEAR(reading->coefficients.line_den[k],
                v.rpc.line_den[k],
                1e-12 + 1e-9 * std::abs(v.rpc.line_den[k]));
  }
  const auto sun = io::ReadRasterSunAngles(ntf);
  ASSERT_TRUE(sun.has_value());
  EXPECT_EQ(sun->angles.source, io::kSunSourceNitfUse00a);
  EXPECT_NEAR(sun->angles.elevation_deg, v.sun.sun_elevation_deg, 0.051);
  EXPECT_NEAR(sun->angles.azimuth_deg, v.sun.sun_azimuth_deg, 0.051);
  const auto time = io::ReadRasterAcquisitionTime(ntf);
  ASSERT_TRUE(time.has_value());
  EXPECT_EQ(time->iso8601, v.acquisition_time);
  // The GeoTIFF copy: RPC tags and the .IMD sidecar's sun angles.
  const std::string tif = (dir1.path() / "images" / (v.name + ".tif")).string();
  const auto tif_rpc = io::ReadRasterRpc(tif);
  ASSERT_TRUE(tif_rpc.has_value());
  EXPECT_EQ(tif_rpc->source, io::kRpcSourceGeotiffTags);
  EXPECT_DOUBLE_EQ(tif_rpc->coefficients.samp_num[1], v.rpc.samp_num[1]);
  const auto tif_sun = io::ReadRasterSunAngles(tif);
  ASSERT_TRUE(tif_sun.has_value());
  EXPECT_EQ(tif_sun->angles.source, io::kSunSourceImdSidecar);
  EXPECT_NEAR(tif_sun->angles.elevation_deg, v.sun.sun_elevation_deg, 0.051);

  // Truth DSM: UTM 17N, north-up, origin on the cell grid, heights of the scene.
  const io::GeoRaster dsm = io::ReadGeoRaster((dir1.path() / "truth" / "SYN_DSM.tif").string());
  EXPECT_EQ(dsm.epsg, 32617);
  EXPECT_EQ(dsm.width(), 128);
  EXPECT_DOUBLE_EQ(dsm.geotransform[1], 0.5);
  EXPECT_DOUBLE_EQ(dsm.geotransform[5], -0.5);
  EXPECT_DOUBLE_EQ(std::fmod(dsm.geotransform[0], 0.5), 0.0);
  const CornerMarker& m = a.scene.marker;
  const int mc = static_cast<int>((0.5 * (m.west_m + m.east_m) - dsm.geotransform[0]) / 0.5);
  const int mr = static_cast<int>((dsm.geotransform[3] - 0.5 * (m.south_m + m.north_m)) / 0.5);
  EXPECT_FLOAT_EQ(dsm.data.at(0, mr, mc), m.height_m);
  // Split files as DFC2019: JSON names, no final newline.
  EXPECT_EQ(ReadBytes(dir1.path() / "train.txt"), "SYN_001_PAN.json\nSYN_002_PAN.json");
  EXPECT_EQ(ReadBytes(dir1.path() / "test.txt"), "");

  o.seed = 8;
  test::TempDir dir3;
  WriteSyntheticDataset(GenerateSyntheticDataset(o, nullptr), dir3.path().string());
  EXPECT_NE(ReadBytes(dir1.path() / "truth" / "SYN_DSM.tif"),
            ReadBytes(dir3.path() / "truth" / "SYN_DSM.tif"));
}

TEST(SynthCommandTest, BadArgumentsExitWithTwoAndNameTheField) {
  test::TempDir dir;
  const std::string out = (dir.path() / "scene").string();
  const auto views = test::RunEogs({"synth", "-o", out, "--views", "0"});
  EXPECT_EQ(views.exit_code, 2);
  EXPECT_THAT(views.err, HasSubstr("views=0"));
  const auto gsd = test::RunEogs({"synth", "-o", out, "--gsd", "-1"});
  EXPECT_EQ(gsd.exit_code, 2);
  EXPECT_THAT(gsd.err, HasSubstr("gsd_m=-1"));
  EXPECT_FALSE(fs::exists(out));
  const auto help = test::RunEogs({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("synth"));
}

TEST(SynthCommandTest, WritesASmallSceneWithProgress) {
  test::TempDir dir;
  const std::string out = (dir.path() / "scene").string();
  const auto result = test::RunEogs({"synth",
                                     "-o",
                                     out,
                                     "--size-m",
                                     "64",
                                     "--views",
                                     "2",
                                     "--gsd",
                                     "1",
                                     "--supersampling",
                                     "1",
                                     "--progress",
                                     "--rgb"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.err,
              HasSubstr("0...10...20...30...40...50...60...70...80...90...100 - done."));
  EXPECT_TRUE(fs::exists(fs::path(out) / "images" / "SYN_002_PAN.ntf"));
  EXPECT_TRUE(fs::exists(fs::path(out) / "images" / "SYN_002_RGB.ntf"));
  EXPECT_TRUE(fs::exists(fs::path(out) / "truth" / "SYN_truth.json"));
  // `eogs info` reads the scene like vendor data: RPC00B TRE, USE00A sun, IDATIM time, 11 bits.
  const auto info = test::RunEogs({"info",
                                   (fs::path(out) / "images" / "SYN_002_PAN.ntf").string(),
                                   (fs::path(out) / "images" / "SYN_002_RGB.ntf").string()});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("RPC: nitf_rpc00b_tre"));
  EXPECT_THAT(info.out, HasSubstr("(nitf_use00a "));
  EXPECT_THAT(info.out, HasSubstr("(nitf_idatim "));
  EXPECT_THAT(info.out, HasSubstr("Bands: 3, Type=UInt16, bit depth 11"));
}

}  // namespace
}  // namespace eogs::synth
