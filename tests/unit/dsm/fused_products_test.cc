// Per-view altitude maps, TSDF and mesh DSMs of a run with known geometry (box_run.h: ground at
// 0 m, an 8 m roof): heights against the truth, the nadir DSM's grid and GeoTIFF conventions,
// mesh DSM against TSDF DSM, the image-shift conventions (warp and camera offset agree, and a
// shift moves the fused geometry the way METHOD §6.7 says), the cleaned mesh's topology and
// colours.
#include "dsm/fused_products.h"

#include "box_run.h"
#include "test_support.h"

#include "dsm/dsm_product.h"
#include "dsm/view_altitude_maps.h"
#include "io/raster_io.h"
#include "mesh/mesh_cleanup.h"
#include "util/error.h"

#include <gdal.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace eogs::dsm {
namespace {

using testing::BoxTruthM;
using testing::DistanceToBoxEdge;
using testing::kBoxCenterUtm;

// Cell centre (metres about c) of (col, row) of a raster.
Eigen::Vector2d CellCenter(const io::GeoRaster& r, int col, int row) {
  return {r.geotransform[0] + (col + 0.5) * r.geotransform[1] - kBoxCenterUtm.x(),
          r.geotransform[3] + (row + 0.5) * r.geotransform[5] - kBoxCenterUtm.y()};
}

// Statistics of |height − truth| over the cells within ±30 m at least `margin_m` from the roof
// outline.
struct TruthError {
  double mean = 0;
  double max = 0;
  int cells = 0;
  int missing = 0;
};
TruthError ErrorAgainstTruth(const io::GeoRaster& dsm, double margin_m) {
  TruthError e;
  for (int row = 0; row < dsm.height(); ++row) {
    for (int col = 0; col < dsm.width(); ++col) {
      const Eigen::Vector2d p = CellCenter(dsm, col, row);
      if (std::abs(p.x()) > 30 || std::abs(p.y()) > 30) continue;
      if (DistanceToBoxEdge(p.x(), p.y()) < margin_m) continue;
      const float h = dsm.data.at(0, row, col);
      if (!std::isfinite(h)) {
        ++e.missing;
        continue;
      }
      const double err = std::abs(h - BoxTruthM(p.x(), p.y()));
      e.mean += err;
      e.max = std::max(e.max, err);
      ++e.cells;
    }
  }
  if (e.cells > 0) e.mean /= e.cells;
  return e;
}

// Mean easting / northing (about c) of the cells higher than 4 m.
Eigen::Vector2d RoofCentroid(const io::GeoRaster& dsm) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int row = 0; row < dsm.height(); ++row) {
    for (int col = 0; col < dsm.width(); ++col) {
      if (dsm.data.at(0, row, col) > 4.0f) {
        sum += CellCenter(dsm, col, row);
        ++n;
      }
    }
  }
  return n > 0 ? Eigen::Vector2d(sum / n) : Eigen::Vector2d(NAN, NAN);
}

class FusedProducts : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    GDALAllRegister();
    run_ = new train::TrainedRun(testing::MakeBoxRun("/nonexistent/box_run"));
    DsmOptions options;
    nadir_ = new DsmProduct(MakeDsm(*run_, options));
    options.method = "tsdf";
    tsdf_ = new DsmProduct(MakeDsm(*run_, options));
    options.method = "mesh";
    mesh_dsm_ = new DsmProduct(MakeDsm(*run_, options));
    MeshOptions mesh_options;
    mesh_ = new MeshProduct(MakeMesh(*run_, mesh_options));
  }
  static inline train::TrainedRun* run_ = nullptr;
  static inline DsmProduct* nadir_ = nullptr;
  static inline DsmProduct* tsdf_ = nullptr;
  static inline DsmProduct* mesh_dsm_ = nullptr;
  static inline MeshProduct* mesh_ = nullptr;
};

TEST(ShiftImage, SamplesAtPPlusShiftWithBorderPadding) {
  util::ImageF ramp(1, 4, 6);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 6; ++x) ramp.at(0, y, x) = static_cast<float>(10 * y + x);
  }
  const util::ImageF out = ShiftImage(ramp, PixelShift{1.25, -0.5});
  EXPECT_FLOAT_EQ(out.at(0, 2, 1), 10 * 1.5 + 2.25);  // image(y − 0.5, x + 1.25)
  EXPECT_FLOAT_EQ(out.at(0, 0, 0), 0 + 1.25);         // row −0.5 clamps to row 0
  EXPECT_FLOAT_EQ(out.at(0, 3, 5), 10 * 2.5 + 5);     // column 6.25 clamps to column 5
  const util::ImageF same = ShiftImage(ramp, PixelShift{});
  EXPECT_EQ(same.data(), ramp.data());
}

TEST(ShiftedCamera, MovesTheProjectionByMinusTheShift) {
  camera::AffineCamera cam = testing::BoxViewCamera(20, 45);
  const Eigen::Vector3d x(0.1, -0.2, 0.05);
  const camera::AffineCamera shifted = ShiftedCamera(cam, PixelShift{3.0, -2.0});
  const Eigen::Vector3d d = shifted.Project(x) - cam.Project(x);
  EXPECT_NEAR(d.x() * cam.width / 2.0, -3.0, 1e-12);  // pixels
  EXPECT_NEAR(d.y() * cam.height / 2.0, 2.0, 1e-12);
  EXPECT_EQ(d.z(), 0.0);
}

TEST(ViewShifts, ReadsTheFileAndNamesBadEntries) {
  test::TempDir dir;
  const std::string good = (dir / "shifts.json").string();
  std::ofstream(good) << R"({"VIEW_001": [1.5, -2], "VIEW_003": [0, 0.25]})";
  const auto shifts = ReadViewShifts(good);
  ASSERT_EQ(shifts.size(), 2u);
  EXPECT_DOUBLE_EQ(shifts.at("VIEW_001").du_px, 1.5);
  EXPECT_DOUBLE_EQ(shifts.at("VIEW_001").dv_px, -2.0);
  const std::string bad = (dir / "bad.json").string();
  std::ofstream(bad) << R"({"shifts": {"VIEW_002": [1]}})";
  try {
    ReadViewShifts(bad);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("VIEW_002"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadViewShifts((dir / "none.json").string()), InputError);
}

TEST_F(FusedProducts, AltitudeMapsOfEveryTrainingViewSeeGroundAndRoof) {
  const std::vector<ViewAltitudeMap> maps = RenderViewAltitudeMaps(*run_, ViewAltitudeOptions{});
  ASSERT_EQ(maps.size(), 4u);
  for (const ViewAltitudeMap& m : maps) {
    ASSERT_EQ(m.view.altitude_m.width(), 220);
    // The image centre sees the roof (8 m; ~1 % of the transmittance leaks past the roof
    // layer), a corner sees the ground (0 m).
    EXPECT_NEAR(m.view.altitude_m.at(0, 110, 110), 8.0, 0.15) << m.view_name;
    EXPECT_NEAR(m.view.altitude_m.at(0, 10, 10), 0.0, 0.05) << m.view_name;
  }
  ViewAltitudeOptions bad;
  bad.shifts["VIEW_404"] = PixelShift{1, 1};
  EXPECT_THROW(RenderViewAltitudeMaps(*run_, bad), ConfigError);
}

TEST_F(FusedProducts, FusedDsmsAreOnTheNadirDsmGrid) {
  for (const DsmProduct* p : {tsdf_, mesh_dsm_}) {
    EXPECT_EQ(p->raster.geotransform, nadir_->raster.geotransform);
    EXPECT_EQ(p->raster.width(), nadir_->raster.width());
    EXPECT_EQ(p->raster.height(), nadir_->raster.height());
    EXPECT_EQ(p->raster.epsg, 32617);
    EXPECT_EQ(p->raster.metadata.at("EOGS_HEIGHT_REFERENCE"),
              nadir_->raster.metadata.at("EOGS_HEIGHT_REFERENCE"));
    ASSERT_TRUE(p->confidence.has_value());
    EXPECT_EQ(p->confidence->geotransform, p->raster.geotransform);
  }
  // plyflatten origin rule on the nadir footprint (pixel centres at ±39.75 m): x_min on a
  // multiple of the cell below, y_max on one above.
  EXPECT_DOUBLE_EQ(tsdf_->grid.x_min_m, std::floor((kBoxCenterUtm.x() - 39.75) / 0.5) * 0.5);
  EXPECT_DOUBLE_EQ(tsdf_->grid.y_max_m, std::ceil((kBoxCenterUtm.y() + 39.75) / 0.5) * 0.5);
  EXPECT_EQ(tsdf_->raster.metadata.at("EOGS_DSM_METHOD"), "tsdf");
  EXPECT_EQ(mesh_dsm_->raster.metadata.at("EOGS_DSM_METHOD"), "mesh");
}

TEST_F(FusedProducts, TsdfAndMeshDsmsRecoverTheBox) {
  const TruthError nadir = ErrorAgainstTruth(nadir_->raster, 1.5);
  const TruthError tsdf = ErrorAgainstTruth(tsdf_->raster, 1.5);
  const TruthError mesh = ErrorAgainstTruth(mesh_dsm_->raster, 1.5);
  RecordProperty("mae_nadir", std::to_string(nadir.mean));
  RecordProperty("mae_tsdf", std::to_string(tsdf.mean));
  RecordProperty("mae_mesh", std::to_string(mesh.mean));
  ASSERT_GT(tsdf.cells, 12000);
  EXPECT_EQ(tsdf.missing, 0);
  EXPECT_LT(tsdf.mean, 0.05);
  EXPECT_LT(tsdf.max, 0.4);
  EXPECT_EQ(mesh.missing, 0);
  EXPECT_LT(mesh.mean, 0.05);
  EXPECT_LT(mesh.max, 0.4);
  // Where both are valid away from the walls the two fused DSMs agree to 5 cm on average.
  double sum = 0;
  int n = 0;
  for (int row = 0; row < tsdf_->raster.height(); ++row) {
    for (int col = 0; col < tsdf_->raster.width(); ++col) {
      const Eigen::Vector2d p = CellCenter(tsdf_->raster, col, row);
      const float a = tsdf_->raster.data.at(0, row, col);
      const float b = mesh_dsm_->raster.data.at(0, row, col);
      if (!std::isfinite(a) || !std::isfinite(b) || DistanceToBoxEdge(p.x(), p.y()) < 1.5) {
        continue;
      }
      sum += std::abs(a - b);
      ++n;
    }
  }
  ASSERT_GT(n, 15000);
  EXPECT_LT(sum / n, 0.05);
}

// The manifest's box ends at 5 m, under the 8 m roof (prepare's height range from tie points can
// miss a tall building): the volume rises to the rendered roof and the TSDF DSM keeps it.
TEST_F(FusedProducts, TheVolumeReachesARoofAboveTheScenesHeightRange) {
  train::TrainedRun low_box = *run_;
  low_box.manifest->frame.max_world.z() = 5.0 / testing::kBoxScaleM;
  DsmOptions options;
  options.method = "tsdf";
  const DsmProduct dsm = MakeDsm(low_box, options);
  ASSERT_TRUE(dsm.fusion.has_value());
  const double top_m = dsm.fusion->volume_min_m[2] + dsm.fusion->volume_voxels[2] * 0.5;
  EXPECT_GE(top_m, testing::kRoofM + 2.0);  // the roof plus the truncation band
  EXPECT_LE(top_m, 5.0 + 7.0 + 0.5);        // at most one box height (7 m) above the box
  const TruthError error = ErrorAgainstTruth(dsm.raster, 1.5);
  EXPECT_EQ(error.missing, 0);
  EXPECT_LT(error.mean, 0.05);
}

TEST_F(FusedProducts, ConfidenceIsTheFusedCosineWeight) {
  // Flat ground seen by four views at 20–26° zenith: Σ cos θ ≈ 3.6 (fewer where a view is
  // occluded by the box); NaN exactly where the DSM is.
  const Eigen::Vector2d far_ground(-30, 25);
  const int col = static_cast<int>((far_ground.x() + kBoxCenterUtm.x() - tsdf_->grid.x_min_m) /
                                   tsdf_->grid.cell_size_m);
  const int row = static_cast<int>((tsdf_->grid.y_max_m - far_ground.y() - kBoxCenterUtm.y()) /
                                   tsdf_->grid.cell_size_m);
  const double expected = std::cos(20 * M_PI / 180) + std::cos(22 * M_PI / 180) +
                          std::cos(24 * M_PI / 180) + std::cos(26 * M_PI / 180);
  EXPECT_NEAR(tsdf_->confidence->data.at(0, row, col), expected, 0.05);
  for (std::size_t k = 0; k < tsdf_->raster.data.data().size(); ++k) {
    ASSERT_EQ(std::isfinite(tsdf_->raster.data.data()[k]),
              std::isfinite(tsdf_->confidence->data.data()[k]));
  }
}

TEST_F(FusedProducts, WarpAndCameraOffsetAgreeAndAShiftMovesTheGeometry) {
  // Every view shifted by +5 px in columns: observation(p) = render(p + 5), so each view's own
  // frame puts the geometry 5 px = 2 m further west (columns run east).
  DsmOptions options;
  options.method = "tsdf";
  for (const std::string& name : run_->view_names) {
    options.fusion.views.shifts[name] = PixelShift{5.0, 0.0};
  }
  const DsmProduct warped = MakeDsm(*run_, options);
  options.fusion.views.shift_mode = ShiftMode::kCameraOffset;
  const DsmProduct offset = MakeDsm(*run_, options);
  const Eigen::Vector2d base = RoofCentroid(tsdf_->raster);
  const Eigen::Vector2d moved = RoofCentroid(warped.raster);
  EXPECT_NEAR(base.x(), 0.0, 0.1);
  EXPECT_NEAR(base.y(), 0.0, 0.1);
  EXPECT_NEAR(moved.x() - base.x(), -5 * testing::kBoxViewPixelM, 0.1);
  EXPECT_NEAR(moved.y() - base.y(), 0.0, 0.1);
  double sum = 0;
  int n = 0;
  for (int row = 0; row < warped.raster.height(); ++row) {
    for (int col = 0; col < warped.raster.width(); ++col) {
      const Eigen::Vector2d p = CellCenter(warped.raster, col, row);
      if (std::abs(p.x()) > 30 || std::abs(p.y()) > 30) continue;
      if (DistanceToBoxEdge(p.x() + 2.0, p.y()) < 1.5) continue;
      sum += std::abs(warped.raster.data.at(0, row, col) - offset.raster.data.at(0, row, col));
      ++n;
    }
  }
  ASSERT_GT(n, 10000);
  EXPECT_LT(sum / n, 0.02);
  ASSERT_TRUE(warped.fusion.has_value());
  EXPECT_EQ(warped.fusion->shift_mode, "warp_altitude");
  EXPECT_EQ(offset.fusion->shift_mode, "camera_offset");
  EXPECT_DOUBLE_EQ(warped.fusion->views[2].shift.du_px, 5.0);
}

TEST_F(FusedProducts, ShiftEstimatorIsCalledWithEachViewsShadedRender) {
  DsmOptions options;
  options.method = "tsdf";
  int calls = 0;
  options.fusion.views.estimate_shift = [&](const io::ManifestView& view,
                                            const train::AppearanceRender& render) {
    ++calls;
    EXPECT_EQ(render.shaded.width(), view.camera.width);
    EXPECT_EQ(render.shaded.channels(), 3);
    return PixelShift{0.0, -5.0};
  };
  const DsmProduct p = MakeDsm(*run_, options);
  EXPECT_EQ(calls, 4);
  // Rows run south: observation(p) = render(p − 5 rows) shows the roof 5 rows = 2 m further
  // south in every view's own frame.
  EXPECT_NEAR(RoofCentroid(p.raster).y() - RoofCentroid(tsdf_->raster).y(), -2.0, 0.1);
}

TEST_F(FusedProducts, CleanedMeshIsAManifoldWithoutSelfIntersectionsOrFloaters) {
  const mesh::MeshTopology topo = mesh::InspectMesh(mesh_->mesh.mesh);
  EXPECT_TRUE(topo.is_valid_polygon_mesh);
  EXPECT_TRUE(topo.is_manifold);
  EXPECT_FALSE(topo.self_intersects);
  EXPECT_GE(topo.smallest_component_faces, mesh::MeshCleanupOptions{}.min_component_faces);
  const FusionRecord& f = mesh_->fusion;
  ASSERT_TRUE(f.has_mesh);
  EXPECT_GT(f.raw_faces, 20000);
  EXPECT_EQ(f.cleanup.holes_after.count, topo.num_boundary_cycles);
  EXPECT_EQ(f.cleanup.holes_after.fillable, 0);
  EXPECT_EQ(mesh_->mesh.epsg, 32617);
}

TEST_F(FusedProducts, MeshVerticesLieOnTheDsmAndTakeTheModelsColours) {
  const mesh::TriangleMesh& m = mesh_->mesh.mesh;
  ASSERT_EQ(m.colors.size(), m.vertices.size());
  const std::vector<Eigen::Vector3d> normals = mesh::VertexNormals(m);
  const io::GeoRaster& dsm = tsdf_->raster;
  int roof = 0, ground = 0;
  Eigen::Vector3d roof_colour = Eigen::Vector3d::Zero(), ground_colour = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m.vertices.size(); i += 3) {
    const Eigen::Vector3d& v = m.vertices[i];
    const double x = v.x() - kBoxCenterUtm.x(), y = v.y() - kBoxCenterUtm.y();
    if (normals[i].z() < 0.95 || std::abs(x) > 30 || std::abs(y) > 30 ||
        DistanceToBoxEdge(x, y) < 1.5) {
      continue;
    }
    const int col = static_cast<int>(std::floor((v.x() - dsm.geotransform[0]) / 0.5));
    const int row = static_cast<int>(std::floor((dsm.geotransform[3] - v.y()) / 0.5));
    ASSERT_NEAR(v.z(), dsm.data.at(0, row, col), 0.25) << x << " " << y;
    if (BoxTruthM(x, y) > 0) {
      roof_colour += m.colors[i].cast<double>();
      ++roof;
    } else {
      ground_colour += m.colors[i].cast<double>();
      ++ground;
    }
  }
  ASSERT_GT(roof, 100);
  ASSERT_GT(ground, 1000);
  EXPECT_LT((roof_colour / roof - testing::kRoofColour.cast<double>()).norm(), 0.05);
  EXPECT_LT((ground_colour / ground - testing::kGroundColour.cast<double>()).norm(), 0.05);
}

TEST_F(FusedProducts, WritesDsmConfidenceAndSidecars) {
  test::TempDir dir;
  const std::string path = (dir / "dsm_tsdf.tif").string();
  WriteDsm(*tsdf_, path);
  EXPECT_EQ(ConfidencePathFor(path), (dir / "dsm_tsdf_confidence.tif").string());
  const io::GeoRaster back = io::ReadGeoRaster(path);
  const io::GeoRaster conf = io::ReadGeoRaster(ConfidencePathFor(path));
  EXPECT_EQ(back.epsg, 32617);
  EXPECT_EQ(conf.geotransform, back.geotransform);
  EXPECT_TRUE(back.has_file_nodata && std::isnan(back.file_nodata));
  EXPECT_EQ(test::ValidateAgainstSchema(path + ".json", "run_metadata.schema.json").exit_code, 0);
  std::ifstream in(path + ".json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "tsdf");
  EXPECT_EQ(j["confidence"]["file"], "dsm_tsdf_confidence.tif");
  EXPECT_EQ(j["fusion"]["views"].size(), 4u);
  EXPECT_DOUBLE_EQ(j["fusion"]["truncation_m"].get<double>(), 2.0);

  const std::string ply = (dir / "mesh.ply").string();
  WriteMesh(*mesh_, ply);
  std::ifstream sidecar(ply + ".json");
  const nlohmann::json s = nlohmann::json::parse(sidecar);
  EXPECT_EQ(s["epsg"], 32617);
  EXPECT_EQ(s["format"], "ply");
  EXPECT_EQ(s["fusion"]["mesh"]["cleanup"]["holes_after"]["count"],
            mesh_->fusion.cleanup.holes_after.count);
  EXPECT_THROW(WriteMesh(*mesh_, (dir / "mesh.obj").string()), ConfigError);
}

}  // namespace
}  // namespace eogs::dsm
