// The DSM product end to end on an in-memory run (render -> points -> grid -> GeoTIFF + sidecar):
// GeoTIFF conventions (EPSG, NaN nodata, band, metadata, COG layout), the provenance sidecar
// against its schema, and the north-up georeferenced nadir render of `eogs render`.
#include "dsm/dsm_product.h"

#include "test_support.h"

#include "camera/scene_frame.h"
#include "camera/sun_camera.h"
#include "dsm/render_products.h"
#include "io/raster_io.h"
#include "util/error.h"

#include <gdal.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace eogs::dsm {
namespace {

constexpr double kMinAltitudeM = -4.5;

// A run with no Gaussian (or one), over a 64 m-scale scene in UTM 17N; nadir raster W × H.
train::TrainedRun MakeRun(const std::string& run_dir, int nadir_w, int nadir_h) {
  train::TrainedRun run;
  run.run_dir = run_dir;
  run.scene_manifest_path = run_dir + "/scene.json";
  io::SceneManifest m;
  m.frame.utm_zone = 17;
  m.frame.north = true;
  m.frame.epsg = 32617;
  m.frame.center_utm = Eigen::Vector3d(435100.0, 3354200.0, 0.0);
  m.frame.scale_m = 64.0;
  camera::SceneFrame frame;
  frame.center_utm = m.frame.center_utm;
  frame.scale_m = m.frame.scale_m;
  m.nadir = camera::NadirCamera(frame, nadir_w, nadir_h);
  io::ManifestView v;
  v.name = "VIEW_001";
  v.split = "train";
  v.camera = m.nadir;
  v.sun_direction_world = Eigen::Vector3d(0, 0, 1.0 / frame.scale_m);
  m.views.push_back(v);
  run.manifest = m;
  run.scale_m = frame.scale_m;
  run.min_altitude_m = kMinAltitudeM;
  run.model.Resize(0, 3);
  run.view_names = {"VIEW_001"};
  run.appearances = {train::ViewAppearance::Identity(3)};
  run.test_appearance = train::ViewAppearance::Identity(3);
  return run;
}

class DsmProductTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { GDALAllRegister(); }
  test::TempDir dir_;
};

TEST_F(DsmProductTest, ReferenceNadirRasterLeavesCellsEmptyWhereItsPixelsAreCoarse) {
  const train::TrainedRun run = MakeRun(dir_.path().string(), 128, 64);
  DsmOptions reference;
  reference.nadir_samples_per_cell = 0;  // the scene's nadir raster as is (METHOD §7.1)
  const DsmProduct p = MakeDsm(run, reference);
  // Nadir columns (northing) are 1 m, rows (easting) 2 m: point centres at E0 − 63 .. E0 + 63,
  // N0 − 63.5 .. N0 + 63.5.
  EXPECT_DOUBLE_EQ(p.grid.x_min_m, 435037.0);
  EXPECT_DOUBLE_EQ(p.grid.y_max_m, 3354263.5);
  EXPECT_EQ(p.grid.width, 253);
  EXPECT_EQ(p.grid.height, 255);
  EXPECT_DOUBLE_EQ(p.nadir_pixel_x_m, 2.0);
  EXPECT_DOUBLE_EQ(p.nadir_pixel_y_m, 1.0);
  EXPECT_EQ(p.num_points, 128 * 64);
  long nan_cells = 0;
  for (float v : p.raster.data.data()) {
    if (std::isnan(v)) {
      ++nan_cells;
    } else {
      ASSERT_FLOAT_EQ(v, static_cast<float>(kMinAltitudeM));
    }
  }
  // 2 m row spacing with 1.5 m blocks leaves every fourth column of cells empty.
  EXPECT_GT(nan_cells, 0);
  EXPECT_EQ(p.num_valid_cells + nan_cells, 253L * 255);
}

TEST_F(DsmProductTest, DefaultNadirRenderHasTwoSamplesPerCellAndFillsTheSameGrid) {
  const train::TrainedRun run = MakeRun(dir_.path().string(), 128, 64);
  const DsmProduct p = MakeDsm(run, DsmOptions{});
  // 2s = 128 m at 2 samples per 0.5 m cell: 512 pixels per side, 0.25 m on the ground.
  EXPECT_EQ(p.nadir_width, 512);
  EXPECT_EQ(p.nadir_height, 512);
  EXPECT_DOUBLE_EQ(p.nadir_pixel_x_m, 0.25);
  EXPECT_DOUBLE_EQ(p.nadir_pixel_y_m, 0.25);
  EXPECT_EQ(p.num_points, 512L * 512);
  // The grid is the reference raster's (the product does not move with the sampling).
  EXPECT_DOUBLE_EQ(p.grid.x_min_m, 435037.0);
  EXPECT_DOUBLE_EQ(p.grid.y_max_m, 3354263.5);
  EXPECT_EQ(p.grid.width, 253);
  EXPECT_EQ(p.grid.height, 255);
  EXPECT_EQ(p.num_valid_cells, 253L * 255);
  for (float v : p.raster.data.data()) ASSERT_FLOAT_EQ(v, static_cast<float>(kMinAltitudeM));
}

TEST(NadirDsmCamera, RefinesTheRasterButNeverCoarsensIt) {
  io::SceneManifest m;
  m.frame.scale_m = 100.0;
  m.nadir = camera::NadirCamera(camera::SceneFrame{}, 300, 700);
  const camera::AffineCamera fine = NadirDsmCamera(m, 0.5, 2.0);  // 200 m at 0.25 m: 800 px
  EXPECT_EQ(fine.width, 800);
  EXPECT_EQ(fine.height, 800);
  EXPECT_TRUE(fine.A.isApprox(m.nadir.A));
  EXPECT_TRUE(fine.b.isApprox(m.nadir.b));
  const camera::AffineCamera coarse = NadirDsmCamera(m, 1.0, 1.0);  // 200 px asked for
  EXPECT_EQ(coarse.width, 300);
  EXPECT_EQ(coarse.height, 700);
  const camera::AffineCamera reference = NadirDsmCamera(m, 0.01, 0.0);
  EXPECT_EQ(reference.width, 300);
  EXPECT_EQ(reference.height, 700);
  EXPECT_THROW(NadirDsmCamera(m, 0.001, 1000.0), ConfigError);  // 2e8 px per side
}

TEST_F(DsmProductTest, GeoTiffConventionsAndSidecarSchema) {
  const train::TrainedRun run = MakeRun(dir_.path().string(), 64, 64);
  DsmOptions o;
  o.cell_size_m = 1.0;
  o.bounds_m = {{435060.0, 3354150.0, 435100.0, 3354250.0}};
  const DsmProduct p = MakeDsm(run, o);
  const std::string path = (dir_ / "dsm.tif").string();
  WriteDsm(p, path);

  const io::GeoRaster r = io::ReadGeoRaster(path);
  EXPECT_EQ(r.width(), 40);
  EXPECT_EQ(r.height(), 100);
  EXPECT_EQ(r.epsg, 32617);
  EXPECT_TRUE(r.has_file_nodata);
  EXPECT_TRUE(std::isnan(r.file_nodata));
  ASSERT_TRUE(r.has_geotransform);
  EXPECT_DOUBLE_EQ(r.geotransform[0], 435060.0);
  EXPECT_DOUBLE_EQ(r.geotransform[1], 1.0);
  EXPECT_DOUBLE_EQ(r.geotransform[3], 3354250.0);
  EXPECT_DOUBLE_EQ(r.geotransform[5], -1.0);
  EXPECT_EQ(r.band_descriptions.at(0), "height");
  EXPECT_EQ(r.band_units.at(0), "metre");
  EXPECT_NE(r.metadata.at("EOGS_HEIGHT_REFERENCE").find("WGS 84 ellipsoid"), std::string::npos);
  EXPECT_EQ(r.metadata.at("EOGS_DSM_METHOD"), "nadir");
  for (float v : r.data.data()) ASSERT_FLOAT_EQ(v, static_cast<float>(kMinAltitudeM));

  const test::CommandResult info = test::RunShell("gdalinfo '" + path + "'");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("LAYOUT=COG"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("Type=Float32"), std::string::npos) << info.out;

  const std::string sidecar = path + ".json";
  const test::CommandResult valid =
      test::ValidateAgainstSchema(sidecar, "run_metadata.schema.json");
  EXPECT_EQ(valid.exit_code, 0) << valid.out << valid.err;
  std::ifstream in(sidecar);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["schema_version"], kRunMetadataSchemaVersion);
  EXPECT_EQ(j["grid"]["origin"], "user_bounds");
  EXPECT_EQ(j["grid"]["width"], 40);
  EXPECT_EQ(j["cell_size_m"], 1.0);
  EXPECT_EQ(j["file"], "dsm.tif");
}

TEST_F(DsmProductTest, SidecarSchemaRejectsAWrongDocument) {
  const std::string bad = (dir_ / "bad.json").string();
  std::ofstream(bad) << R"({"schema_version": "1.0", "product": "dsm", "method": "lidar"})";
  EXPECT_NE(test::ValidateAgainstSchema(bad, "run_metadata.schema.json").exit_code, 0);
}

TEST_F(DsmProductTest, BoundsOutsideTheSceneAndBadOptionsAreRejected) {
  const train::TrainedRun run = MakeRun(dir_.path().string(), 32, 32);
  DsmOptions o;
  o.bounds_m = {{0.0, 0.0, 10.0, 10.0}};
  EXPECT_THROW(MakeDsm(run, o), InputError);
  DsmOptions m;
  m.method = "lidar";
  EXPECT_THROW(MakeDsm(run, m), ConfigError);
  DsmOptions negative;
  negative.nadir_samples_per_cell = -1;
  EXPECT_THROW(MakeDsm(run, negative), ConfigError);
  train::TrainedRun no_manifest = run;
  no_manifest.manifest.reset();
  try {
    MakeDsm(no_manifest, DsmOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("train_report.json"), std::string::npos) << e.what();
  }
}

TEST_F(DsmProductTest, NadirRenderIsNorthUpAndGeoreferenced) {
  train::TrainedRun run = MakeRun(dir_.path().string(), 128, 64);
  // One small opaque Gaussian on a pixel centre, 17 m east and 31.5 m south of the centre, 3 m up.
  run.model.Resize(1, 3);
  const double s = run.scale_m;
  run.model.means = {
      static_cast<float>(17 / s), static_cast<float>(-31.5 / s), static_cast<float>(3 / s)};
  run.model.log_scales.assign(3, static_cast<float>(std::log(1.0 / s)));
  run.model.opacity_logits = {8.0f};
  const RenderedRunView view = RenderRunView(run, kNadirViewName);
  ASSERT_TRUE(view.georeferenced);
  EXPECT_EQ(view.epsg, 32617);
  const io::GeoRaster alt = ProductRaster(view, "altitude");
  ASSERT_EQ(alt.width(), 64);    // easting follows the nadir rows
  ASSERT_EQ(alt.height(), 128);  // northing follows the nadir columns
  EXPECT_DOUBLE_EQ(alt.geotransform[0], 435100.0 - 64);
  EXPECT_DOUBLE_EQ(alt.geotransform[1], 2.0);
  EXPECT_DOUBLE_EQ(alt.geotransform[3], 3354200.0 + 64);
  EXPECT_DOUBLE_EQ(alt.geotransform[5], -1.0);
  const io::GeoRaster opacity = ProductRaster(view, "opacity");
  int best_x = 0, best_y = 0;
  for (int y = 0; y < opacity.height(); ++y)
    for (int x = 0; x < opacity.width(); ++x)
      if (opacity.data.at(0, y, x) > opacity.data.at(0, best_y, best_x)) best_x = x, best_y = y;
  const double e = alt.geotransform[0] + (best_x + 0.5) * alt.geotransform[1];
  const double n = alt.geotransform[3] + (best_y + 0.5) * alt.geotransform[5];
  EXPECT_NEAR(e, 435100.0 + 17, 1e-6);
  EXPECT_NEAR(n, 3354200.0 - 31.5, 1e-6);
  EXPECT_GT(opacity.data.at(0, best_y, best_x), 0.5f);
  EXPECT_GT(alt.data.at(0, best_y, best_x), 0.0f);  // pulled up from −4.5 m towards 3 m
  EXPECT_EQ(ProductRaster(view, "image").bands(), 3);
  EXPECT_THROW(ProductRaster(view, "depth"), ConfigError);
}

TEST_F(DsmProductTest, UnknownViewNamesTheAvailableOnes) {
  const train::TrainedRun run = MakeRun(dir_.path().string(), 16, 16);
  try {
    RenderRunView(run, "VIEW_999");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("VIEW_001"), std::string::npos) << e.what();
  }
  const RenderedRunView v = RenderRunView(run, "VIEW_001");
  EXPECT_EQ(v.appearance, "training view");
  EXPECT_FALSE(v.georeferenced);
}

}  // namespace
}  // namespace eogs::dsm
