#include "box_scene.h"
#include "test_support.h"

#include "fusion/marching_cubes.h"
#include "fusion/range_image.h"
#include "fusion/tsdf_dsm.h"
#include "fusion/tsdf_volume.h"
#include "mesh/dsm_from_mesh.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_cleanup.h"
#include "mesh/ply_io.h"
#include "util/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace eogs::fusion {
namespace {

using test::BoxScene;

constexpr int kEpsg = 32617;
const Eigen::Vector3d kCenterUtm(435000.0, 3354000.0, 0.0);

// Four oblique views (zenith 20–30°) from four azimuths: every ground point away from the
// boxes is seen by several views.
std::vector<AltitudeView> BoxViews(const BoxScene& scene) {
  std::vector<AltitudeView> views;
  const double zenith[4] = {25, 30, 20, 28};
  for (int k = 0; k < 4; ++k) {
    views.push_back(test::RenderAltitude(
        scene, test::ObliqueCamera(scene, zenith[k], 45.0 + 90.0 * k, 62.0, 310)));
  }
  return views;
}

VolumeBounds BoxBounds() {
  VolumeBounds b;
  b.min_m = Eigen::Vector3d(-40, -40, 0);
  b.max_m = Eigen::Vector3d(40, 40, 40);
  return b;
}

// Fused once for the tests that read it.
const TsdfVolume& BoxVolume() {
  static const TsdfVolume* volume = [] {
    const BoxScene scene = test::DefaultBoxScene();
    auto* v = new TsdfVolume(TsdfOptions{}, BoxBounds(), scene.scale_m);
    v->Integrate(BoxViews(scene));
    return v;
  }();
  return *volume;
}

TEST(RangeImage, FlatGroundNormalPointsDownAndWeightIsCosineOfZenith) {
  BoxScene flat;
  flat.boxes.clear();
  const camera::AffineCamera cam = test::ObliqueCamera(flat, 30.0, 10.0, 50.0, 64);
  const RangeImage range = BuildRangeImage(test::RenderAltitude(flat, cam));
  for (int r = 3; r < 60; r += 7) {
    for (int c = 3; c < 60; c += 7) {
      EXPECT_NEAR(range.normal_world.at(2, r, c), -1.0, 1e-5);
      EXPECT_NEAR(range.weight.at(0, r, c), std::cos(30.0 * std::numbers::pi / 180.0), 1e-5);
    }
  }
  EXPECT_NEAR(range.view_dir_world.z(), std::cos(30.0 * std::numbers::pi / 180.0), 1e-9);
}

TEST(RangeImage, EdgeAwareNormalsStayVerticalNextToAStep) {
  BoxScene scene = test::DefaultBoxScene();
  const camera::AffineCamera cam = test::ObliqueCamera(scene, 0.0, 0.0, 40.0, 160);
  const RangeImage range = BuildRangeImage(test::RenderAltitude(scene, cam));
  // Pixel columns just west and east of the roof edge at x = -6 m (0.5 m pixels): the one-sided
  // differences keep each side's plane.
  const int row = 80 - 8;  // y = +3.75 m, on the box's footprint span
  for (int col : {66, 67, 68, 69}) {
    EXPECT_NEAR(range.normal_world.at(2, row, col), -1.0, 1e-5) << "col " << col;
  }
}

// Absolute errors of the TSDF DSM on roofs and ground at least 2 m from any box edge.
std::vector<double> DsmErrors(const TsdfVolume& volume, const BoxScene& scene, int* roof_cells) {
  const io::RasterGrid grid = DsmGridForVolume(volume, kCenterUtm, kEpsg, 0.5);
  const TsdfDsm dsm = DsmFromTsdf(volume, kCenterUtm, kEpsg, grid);
  EXPECT_EQ(dsm.dsm.epsg, kEpsg);
  std::vector<double> errors;
  *roof_cells = 0;
  for (int row = 0; row < grid.height; ++row) {
    for (int col = 0; col < grid.width; ++col) {
      const double x = grid.geotransform[0] + (col + 0.5) * 0.5 - kCenterUtm.x();
      const double y = grid.geotransform[3] - (row + 0.5) * 0.5 - kCenterUtm.y();
      if (std::abs(x) > 32 || std::abs(y) > 32 || scene.DistanceToEdges(x, y) < 2.0) continue;
      const float z = dsm.dsm.data.at(0, row, col);
      EXPECT_TRUE(std::isfinite(z)) << x << " " << y;
      EXPECT_GT(dsm.confidence.data.at(0, row, col), 0.5f);
      errors.push_back(std::abs(z - scene.HeightAt(x, y)));
      *roof_cells += scene.HeightAt(x, y) > scene.ground_m;
    }
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

TEST(Tsdf, BoxSceneDsmMatchesTruthAwayFromEdges) {
  int roof = 0;
  const std::vector<double> errors = DsmErrors(BoxVolume(), test::DefaultBoxScene(), &roof);
  ASSERT_GT(errors.size(), 10000u);
  EXPECT_GT(roof, 1500);
  EXPECT_LT(Mean(errors), 0.05);
  // The reference samples altitude maps bilinearly across occlusion edges: cells in the
  // occlusion shadow of a box (up to ~9 m from it here) get up to ~0.7 m of error. 99 % are
  // within 0.25 m.
  EXPECT_LT(errors[errors.size() * 99 / 100], 0.25);
  EXPECT_LT(errors.back(), 1.0);
  RecordProperty("mean_abs_error_m", std::to_string(Mean(errors)));
  RecordProperty("max_abs_error_m", std::to_string(errors.back()));
}

TEST(Tsdf, DroppingObservationsAcrossOcclusionEdgesBoundsTheError) {
  const BoxScene scene = test::DefaultBoxScene();
  TsdfOptions options;
  options.max_altitude_jump_m = 1.0;
  TsdfVolume volume(options, BoxBounds(), scene.scale_m);
  volume.Integrate(BoxViews(scene));
  int roof = 0;
  const std::vector<double> errors = DsmErrors(volume, scene, &roof);
  ASSERT_GT(errors.size(), 10000u);
  EXPECT_LT(Mean(errors), 0.05);
  EXPECT_LT(errors.back(), 0.25);
  RecordProperty("max_abs_error_m", std::to_string(errors.back()));
}

TEST(Tsdf, VolumeVoxelCentresAndDims) {
  TsdfVolume volume(TsdfOptions{}, BoxBounds(), 100.0);
  EXPECT_EQ(volume.dims(), Eigen::Vector3i(161, 161, 81));  // floor(80/0.5)+1, floor(40/0.5)+1
  EXPECT_TRUE(volume.VoxelCenter(0, 0, 0).isApprox(Eigen::Vector3d(-39.75, -39.75, 0.25)));
  EXPECT_TRUE(volume.VoxelCenter(2, 0, 0).isApprox(Eigen::Vector3d(-38.75, -39.75, 0.25)));
  const VolumeBounds snapped = SceneVolumeBounds(Eigen::Vector3d(-0.4, -0.4, 0),
                                                 Eigen::Vector3d(0.4, 0.4, 0.3),
                                                 100.0,
                                                 Eigen::Vector3d(435000.3, 3354000.1, 0),
                                                 0.5);
  EXPECT_NEAR(std::fmod(snapped.min_m.x() + 435000.3, 0.5), 0.0, 1e-9);
  EXPECT_NEAR(std::fmod(snapped.min_m.y() + 3354000.1, 0.5), 0.0, 1e-9);
  EXPECT_LE(snapped.min_m.x(), -40.0);
}

TEST(Tsdf, OptionsAreChecked) {
  TsdfOptions bad;
  bad.voxel_m = 0;
  EXPECT_THROW(bad.Check(), ConfigError);
  bad = TsdfOptions{};
  bad.truncation_factor = 0.5;
  EXPECT_THROW(bad.Check(), ConfigError);
  VolumeBounds empty;
  EXPECT_THROW(TsdfVolume(TsdfOptions{}, empty, 1.0), ConfigError);
}

TEST(Tsdf, ZeroWeightObservationsLeaveVoxelsUntouchedAndFinite) {
  BoxScene flat;
  const camera::AffineCamera cam = test::ObliqueCamera(flat, 20.0, 0.0, 40.0, 80);
  AltitudeView half = test::RenderAltitude(flat, cam);
  for (int r = 0; r < 80; ++r) {
    for (int c = 40; c < 80; ++c) half.altitude_m.at(0, r, c) = NAN;  // no normal: weight 0
  }
  AltitudeView none = half;
  std::fill(none.altitude_m.data().begin(), none.altitude_m.data().end(), NAN);
  TsdfOptions options;
  options.apply_priors = false;
  TsdfVolume volume(options, BoxBounds(), flat.scale_m);
  volume.Integrate({half, none});
  ASSERT_GT(volume.num_blocks(), 0u);
  int seen = 0, untouched = 0;
  for (int k = 0; k < volume.dims().z(); ++k) {
    for (int j = 0; j < volume.dims().y(); ++j) {
      for (int i = 0; i < volume.dims().x(); ++i) {
        const TsdfVolume::Voxel v = volume.At(i, j, k);
        ASSERT_TRUE(std::isfinite(v.tsdf) && std::isfinite(v.weight));
        if (v.weight > 0) ++seen;
        if (v.weight == 0) {
          ASSERT_EQ(v.tsdf, 1.0f);
          ++untouched;
        }
      }
    }
  }
  EXPECT_GT(seen, 1000);
  // East of the NaN border (x > ~4 m at the ground) nothing was observed.
  const int i_east = 120;   // x = 20 m
  const int k_ground = 20;  // z = 10.25 m
  EXPECT_EQ(volume.At(i_east, 80, k_ground).weight, 0.0f);
  EXPECT_GT(volume.At(40, 80, k_ground).weight, 0.0f);
}

TEST(Tsdf, PriorsFloorIsolatedVoxelAndColumnFill) {
  TsdfOptions options;
  options.apply_priors = false;
  TsdfVolume volume(options, BoxBounds(), 100.0);
  // Column (10, 10): an observed surface at k = 30 (occupied 29..30, free above).
  volume.SetVoxelForTest(10, 10, 31, {0.4f, 2.0f});
  volume.SetVoxelForTest(10, 10, 30, {-0.2f, 2.0f});
  volume.SetVoxelForTest(10, 10, 29, {-0.7f, 2.0f});
  // Allocated but untouched voxel below it, in the same block column.
  volume.SetVoxelForTest(10, 10, 20, {1.0f, 0.0f});
  // Column (50, 50): a lone occupied voxel at k = 40 and nothing else.
  volume.SetVoxelForTest(50, 50, 40, {-0.5f, 1.0f});
  volume.FinishIntegrationForTest();
  volume.ApplyPriors();
  // Floor everywhere.
  EXPECT_EQ(volume.At(100, 100, 0).tsdf, -1.0f);
  EXPECT_EQ(volume.At(10, 10, 0).tsdf, -1.0f);
  // Isolated voxel reset to untouched.
  EXPECT_EQ(volume.At(50, 50, 40).tsdf, 1.0f);
  EXPECT_EQ(volume.At(50, 50, 40).weight, 0.0f);
  // ... but its column is still filled below it (the pre-edit mask, as the reference).
  EXPECT_EQ(volume.At(50, 50, 39).tsdf, -1.0f);
  EXPECT_EQ(volume.At(50, 50, 10).tsdf, -1.0f);
  // Connected occupied voxels stay; untouched voxels below are filled (allocated or not).
  EXPECT_EQ(volume.At(10, 10, 30).tsdf, -0.2f);
  EXPECT_EQ(volume.At(10, 10, 20).tsdf, -1.0f);
  EXPECT_EQ(volume.At(10, 10, 5).tsdf, -1.0f);
  EXPECT_EQ(volume.At(10, 10, 31).tsdf, 0.4f);
  EXPECT_EQ(volume.At(10, 10, 40).tsdf, 1.0f);
  // Sub-voxel zero crossing between k = 30 (-0.2) and 31 (0.4): 1/3 of a voxel above centre 30.
  const ColumnSurface s = volume.Surface(10, 10);
  EXPECT_TRUE(s.observed);
  EXPECT_NEAR(s.z_m, volume.VoxelCenter(10, 10, 30).z() + 0.5 / 3.0, 1e-6);
  EXPECT_FALSE(volume.Surface(100, 100).observed);
}

// A DSM grid on the columns' lattice in x but half a cell off in y interpolates the two
// columns it falls between (not the nearest one) and leaves x exact.
TEST(Tsdf, DsmInterpolatesOnlyAlongTheAxisOffTheColumnLattice) {
  TsdfOptions options;
  options.apply_priors = false;
  TsdfVolume volume(options, BoxBounds(), 100.0);
  // Column (10, 10): surface 1/3 voxel above the centre of k = 30; column (10, 11): of k = 40.
  for (const auto& [j, k] : {std::pair{10, 30}, std::pair{11, 40}}) {
    volume.SetVoxelForTest(10, j, k + 1, {0.4f, 2.0f});
    volume.SetVoxelForTest(10, j, k, {-0.2f, 2.0f});
  }
  volume.FinishIntegrationForTest();
  const double z10 = volume.Surface(10, 10).z_m, z11 = volume.Surface(10, 11).z_m;
  ASSERT_NEAR(z11 - z10, 10 * options.voxel_m, 1e-6);
  const double v = volume.voxel_m();
  const Eigen::Vector3d lo = volume.origin_m() + kCenterUtm;
  io::RasterGrid grid;
  grid.width = 1;
  grid.height = 1;
  // The one cell's centre: x on column 10's centre, y halfway between rows 10 and 11.
  grid.geotransform = {lo.x() + 10 * v, v, 0.0, lo.y() + 11.5 * v, 0.0, -v};
  grid.crs_wkt = io::CrsWktFromUserInput("EPSG:32617", "epsg");
  const TsdfDsm dsm = DsmFromTsdf(volume, kCenterUtm, kEpsg, grid);
  EXPECT_NEAR(dsm.dsm.data.at(0, 0, 0), 0.5 * (z10 + z11) + kCenterUtm.z(), 1e-4);
  EXPECT_NEAR(dsm.confidence.data.at(0, 0, 0), 2.0, 1e-5);
}

TEST(Tsdf, BlocksScaleWithTheSurfaceNotTheBox) {
  // A flat plane under a 256 m × 256 m × 120 m box: the dense box holds 64 × 64 × 31 blocks.
  BoxScene flat;
  flat.scale_m = 300.0;
  flat.ground_m = 50.0;
  VolumeBounds bounds;
  bounds.min_m = Eigen::Vector3d(-128, -128, 0);
  bounds.max_m = Eigen::Vector3d(128, 128, 120);
  TsdfVolume volume(TsdfOptions{}, bounds, flat.scale_m);
  volume.Integrate({test::RenderAltitude(flat, test::ObliqueCamera(flat, 20.0, 30.0, 150.0, 300))});
  const double footprint_blocks = (256.0 / 4.0) * (256.0 / 4.0);  // 4 m × 4 m per block column
  const double box_blocks = footprint_blocks * std::ceil(241.0 / 8.0);
  // Band ±(2 + 0.5) m along a 20° ray (±2.35 m vertically) around 50 m: blocks 44–56 m, i.e. 3
  // blocks per block column (a few more at the borders).
  EXPECT_GE(volume.num_blocks(), footprint_blocks * 0.9);
  EXPECT_LE(volume.num_blocks(), footprint_blocks * 3.2);
  EXPECT_LT(volume.num_blocks(), box_blocks / 10);
  RecordProperty("blocks", std::to_string(volume.num_blocks()));
  RecordProperty("memory_bytes", std::to_string(volume.MemoryBytes()));
  // The plane is found exactly, and the fill below it is implicit (no block under the band).
  EXPECT_NEAR(volume.Surface(256, 256).z_m, 50.0, 1e-3);
  EXPECT_EQ(volume.At(256, 256, 20).tsdf, -1.0f);
}

TEST(MarchingCubes, SphereIsAClosedManifoldWithTheRightAreaAndVolume) {
  const double radius = 14.3;
  MarchingCubesGrid grid;
  grid.dims = Eigen::Vector3i(36, 36, 36);
  grid.origin = Eigen::Vector3d(-17.5, -17.5, -17.5);
  grid.spacing = 1.0;
  grid.value = [&](int i, int j, int k) {
    const Eigen::Vector3d p = grid.origin + Eigen::Vector3d(i, j, k) * grid.spacing;
    return static_cast<float>(p.norm() - radius);
  };
  const mesh::TriangleMesh m = MarchingCubes(grid);
  const double area = 4 * std::numbers::pi * radius * radius;
  const double volume = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  EXPECT_NEAR(mesh::SurfaceArea(m) / area, 1.0, 0.02);
  EXPECT_NEAR(mesh::SignedVolume(m) / volume, 1.0, 0.02);  // positive: oriented outwards
  const mesh::MeshTopology topo = mesh::InspectMesh(m);
  EXPECT_TRUE(topo.is_manifold);
  EXPECT_TRUE(topo.is_closed);
  EXPECT_FALSE(topo.self_intersects);
  EXPECT_EQ(topo.num_components, 1);
}

TEST(MarchingCubes, RandomFieldGivesClosedManifoldInEveryCaseIncludingAmbiguousOnes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  const int n = 14;
  std::vector<float> values(n * n * n);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const bool border = i == 0 || j == 0 || k == 0 || i == n - 1 || j == n - 1 || k == n - 1;
        values[(k * n + j) * n + i] = border ? 1.0f : uniform(rng);
      }
    }
  }
  MarchingCubesGrid grid;
  grid.dims = Eigen::Vector3i(n, n, n);
  grid.value = [&](int i, int j, int k) { return values[(k * n + j) * n + i]; };
  const mesh::TriangleMesh m = MarchingCubes(grid);
  ASSERT_GT(m.num_faces(), 1000);
  const mesh::MeshTopology topo = mesh::InspectMesh(m);
  EXPECT_TRUE(topo.is_manifold);
  EXPECT_TRUE(topo.is_closed);
  EXPECT_GT(mesh::SignedVolume(m), 0.0);
}

// Box scene: TSDF -> marching cubes -> CGAL cleanup -> PLY / glb -> back onto the DSM.
class BoxMesh : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const TsdfVolume& volume = BoxVolume();
    mesh_ = new mesh::GeoMesh;
    mesh_->mesh = volume.ExtractMesh();
    for (Eigen::Vector3d& v : mesh_->mesh.vertices) v += kCenterUtm;
    mesh_->epsg = kEpsg;
    raw_faces_ = mesh_->mesh.num_faces();
    report_ = new mesh::MeshCleanupReport(mesh::CleanMesh(mesh_->mesh));
    grid_ = new io::RasterGrid(DsmGridForVolume(volume, kCenterUtm, kEpsg, 0.5));
    tsdf_dsm_ = new TsdfDsm(DsmFromTsdf(volume, kCenterUtm, kEpsg, *grid_));
  }
  // Height of the TSDF DSM at a UTM point (nearest cell), NaN outside.
  static float DsmAt(const Eigen::Vector3d& p) {
    const int col = static_cast<int>(std::floor((p.x() - grid_->geotransform[0]) / 0.5));
    const int row = static_cast<int>(std::floor((grid_->geotransform[3] - p.y()) / 0.5));
    if (col < 0 || row < 0 || col >= grid_->width || row >= grid_->height) return NAN;
    return tsdf_dsm_->dsm.data.at(0, row, col);
  }
  // Checks that vertices away from the box edges lie on the DSM surface.
  static void ExpectOnDsm(const mesh::GeoMesh& m, double tolerance_m) {
    const BoxScene scene = test::DefaultBoxScene();
    const std::vector<Eigen::Vector3d> normals = mesh::VertexNormals(m.mesh);
    int checked = 0;
    for (std::size_t i = 0; i < m.mesh.vertices.size(); i += 7) {
      const Eigen::Vector3d& p = m.mesh.vertices[i];
      // Points of the top surface (the DSM describes those, not the walls).
      if (normals[i].z() < 0.95) continue;
      const double x = p.x() - kCenterUtm.x(), y = p.y() - kCenterUtm.y();
      if (std::abs(x) > 32 || std::abs(y) > 32 || scene.DistanceToEdges(x, y) < 2.0) continue;
      ASSERT_NEAR(p.z(), DsmAt(p), tolerance_m) << x << " " << y;
      ++checked;
    }
    EXPECT_GT(checked, 500);
  }
  static inline mesh::GeoMesh* mesh_ = nullptr;
  static inline mesh::MeshCleanupReport* report_ = nullptr;
  static inline io::RasterGrid* grid_ = nullptr;
  static inline TsdfDsm* tsdf_dsm_ = nullptr;
  static inline int raw_faces_ = 0;
};

TEST_F(BoxMesh, CleanedMeshIsAManifoldWithoutSelfIntersectionsOrFloaters) {
  ASSERT_GT(raw_faces_, 10000);
  const mesh::MeshTopology topo = mesh::InspectMesh(mesh_->mesh);
  EXPECT_TRUE(topo.is_manifold);
  EXPECT_FALSE(topo.self_intersects);
  EXPECT_GE(topo.smallest_component_faces, mesh::MeshCleanupOptions{}.min_component_faces);
  EXPECT_FALSE(report_->self_intersecting_after);
  // Only the outer border of the terrain stays open.
  EXPECT_EQ(report_->holes_after.count, topo.num_boundary_cycles);
  EXPECT_LE(report_->holes_after.fillable, 0);
  RecordProperty("holes_before", std::to_string(report_->holes_before.count));
  RecordProperty("hole_area_before_m2", std::to_string(report_->holes_before.area_m2));
  RecordProperty("holes_filled", std::to_string(report_->holes_filled));
  RecordProperty("faces_raw", std::to_string(raw_faces_));
  RecordProperty("self_intersecting_before", std::to_string(report_->self_intersecting_before));
  RecordProperty("seconds",
                 std::to_string(report_->seconds_repair) + " " +
                     std::to_string(report_->seconds_self_intersections) + " " +
                     std::to_string(report_->seconds_holes) + " " +
                     std::to_string(report_->seconds_final));
  RecordProperty("holes_after", std::to_string(report_->holes_after.count));
}

TEST_F(BoxMesh, MeshDsmAgreesWithTsdfDsm) {
  const io::GeoRaster mesh_dsm = mesh::DsmFromMesh(*mesh_, *grid_);
  const BoxScene scene = test::DefaultBoxScene();
  double sum = 0;
  int n = 0;
  for (int row = 0; row < grid_->height; ++row) {
    for (int col = 0; col < grid_->width; ++col) {
      const double x = grid_->geotransform[0] + (col + 0.5) * 0.5 - kCenterUtm.x();
      const double y = grid_->geotransform[3] - (row + 0.5) * 0.5 - kCenterUtm.y();
      if (std::abs(x) > 32 || std::abs(y) > 32) continue;
      const float a = mesh_dsm.data.at(0, row, col), b = tsdf_dsm_->dsm.data.at(0, row, col);
      ASSERT_TRUE(std::isfinite(a) && std::isfinite(b));
      if (scene.DistanceToEdges(x, y) < 2.0) continue;
      sum += std::abs(a - b);
      ++n;
    }
  }
  EXPECT_LT(sum / n, 0.05);
}

TEST_F(BoxMesh, PlyRoundTripKeepsUtmToTheMicrometre) {
  test::TempDir dir;
  const std::string path = (dir.path() / "mesh.ply").string();
  mesh::WritePly(path, *mesh_);
  const mesh::GeoMesh back = mesh::ReadPly(path);
  EXPECT_EQ(back.epsg, kEpsg);
  ASSERT_EQ(back.mesh.num_vertices(), mesh_->mesh.num_vertices());
  ASSERT_EQ(back.mesh.num_faces(), mesh_->mesh.num_faces());
  for (int i = 0; i < back.mesh.num_vertices(); ++i) {
    ASSERT_LT((back.mesh.vertices[i] - mesh_->mesh.vertices[i]).norm(), 1e-6);
  }
  EXPECT_EQ(back.mesh.faces, mesh_->mesh.faces);
  ExpectOnDsm(back, 0.25);
}

TEST_F(BoxMesh, GlbIsValidAndLandsOnTheDsm) {
  test::TempDir dir;
  const std::string path = (dir.path() / "mesh.glb").string();
  mesh::WriteGlb(path, *mesh_);
  ASSERT_TRUE(std::filesystem::exists(path + ".json"));
  const mesh::GeoMesh back = mesh::ReadGlb(path);
  EXPECT_EQ(back.epsg, kEpsg);
  ASSERT_EQ(back.mesh.num_vertices(), mesh_->mesh.num_vertices());
  for (int i = 0; i < back.mesh.num_vertices(); i += 11) {
    ASSERT_LT((back.mesh.vertices[i] - mesh_->mesh.vertices[i]).norm(), 1e-3);
  }
  ExpectOnDsm(back, 0.25);

  const std::filesystem::path tools = test::SourceDir() / "build" / "node_tools";
  if (test::RunShell("command -v node >/dev/null").exit_code != 0 ||
      !std::filesystem::exists(tools / "node_modules" / "gltf-validator")) {
    GTEST_SKIP() << "node or the npm package gltf-validator is absent (scripts/install_deps.sh "
                    "installs it into build/node_tools)";
  }
  const test::CommandResult result = test::RunShell(
      "node " + (test::SourceDir() / "tests" / "support" / "gltf_validate.js").string() + " " +
      tools.string() + " " + path);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("\"errors\":0,"), std::string::npos) << result.out;
}

}  // namespace
}  // namespace eogs::fusion
