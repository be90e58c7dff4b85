#include "mesh/mesh_cleanup.h"

#include "fusion/marching_cubes.h"
#include "mesh/triangle_mesh.h"
#include "util/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eogs::mesh {
namespace {

// Level set of the union of spheres (centre, radius) on a 1 m grid over [-20, 20]³.
TriangleMesh Spheres(const std::vector<std::pair<Eigen::Vector3d, double>>& spheres) {
  fusion::MarchingCubesGrid grid;
  grid.dims = Eigen::Vector3i(41, 41, 41);
  grid.origin = Eigen::Vector3d(-20, -20, -20);
  grid.value = [&](int i, int j, int k) {
    const Eigen::Vector3d p = grid.origin + Eigen::Vector3d(i, j, k);
    double d = 1e9;
    for (const auto& [c, r] : spheres) d = std::min(d, (p - c).norm() - r);
    return static_cast<float>(d);
  };
  return fusion::MarchingCubes(grid);
}

TEST(MeshCleanup, RemovesFloatersAndKeepsTheMainSurface) {
  TriangleMesh m = Spheres({{Eigen::Vector3d(-4, 0, 0), 12.0}, {Eigen::Vector3d(15, 15, 15), 1.6}});
  ASSERT_EQ(InspectMesh(m).num_components, 2);
  const int faces = m.num_faces();
  const MeshCleanupReport report = CleanMesh(m);
  EXPECT_EQ(report.components_before, 2);
  EXPECT_EQ(report.components_removed, 1);
  const MeshTopology topo = InspectMesh(m);
  EXPECT_EQ(topo.num_components, 1);
  EXPECT_TRUE(topo.is_closed);
  EXPECT_TRUE(topo.is_manifold);
  EXPECT_FALSE(topo.self_intersects);
  EXPECT_GT(m.num_faces(), faces * 0.9);
}

TEST(MeshCleanup, FillsSmallHolesAndReportsThem) {
  TriangleMesh m = Spheres({{Eigen::Vector3d::Zero(), 12.0}});
  const double area = SurfaceArea(m);
  // Punch a hole: drop the faces whose centroid is near the north pole.
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& f : m.faces) {
    const Eigen::Vector3d c = (m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3.0;
    if ((c - Eigen::Vector3d(0, 0, 12)).norm() > 3.0) kept.push_back(f);
  }
  ASSERT_LT(kept.size(), m.faces.size());
  m.faces = kept;
  MeshCleanupOptions options;
  options.min_component_faces = 10;
  const MeshCleanupReport report = CleanMesh(m, options);
  EXPECT_EQ(report.holes_before.count, 1);
  EXPECT_NEAR(report.holes_before.area_m2, M_PI * 9.0, 0.25 * M_PI * 9.0);
  EXPECT_EQ(report.holes_filled, 1);
  EXPECT_EQ(report.holes_after.count, 0);
  const MeshTopology topo = InspectMesh(m);
  EXPECT_TRUE(topo.is_closed);
  EXPECT_TRUE(topo.is_manifold);
  EXPECT_FALSE(topo.self_intersects);
  EXPECT_NEAR(SurfaceArea(m) / area, 1.0, 0.02);
}

TEST(MeshCleanup, LargeBordersStayOpen) {
  TriangleMesh m = Spheres({{Eigen::Vector3d::Zero(), 12.0}});
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& f : m.faces) {
    if (m.vertices[f[0]].z() > 0 && m.vertices[f[1]].z() > 0 && m.vertices[f[2]].z() > 0) {
      kept.push_back(f);
    }
  }
  m.faces = kept;  // a hemisphere: its rim (~75 m) is above the area cap
  const MeshCleanupReport report = CleanMesh(m);
  EXPECT_EQ(report.holes_before.count, 1);
  EXPECT_EQ(report.holes_before.fillable, 0);
  EXPECT_EQ(report.holes_after.count, 1);
  EXPECT_TRUE(InspectMesh(m).is_manifold);
}

TEST(MeshCleanup, RemovesDegenerateFaces) {
  TriangleMesh m = Spheres({{Eigen::Vector3d::Zero(), 8.0}});
  const int faces = m.num_faces();
  m.faces.emplace_back(m.faces[0][0], m.faces[0][0], m.faces[0][1]);  // repeated vertex
  const MeshCleanupReport report = CleanMesh(m);
  EXPECT_GE(report.degenerate_faces_removed, 1);
  EXPECT_EQ(m.num_faces(), faces);
  EXPECT_TRUE(InspectMesh(m).is_closed);
}

TEST(MeshCleanup, OptionsAreChecked) {
  MeshCleanupOptions options;
  options.simplify_edge_ratio = 0;
  EXPECT_THROW(options.Check(), ConfigError);
  options = MeshCleanupOptions{};
  options.max_hole_edges = -1;
  EXPECT_THROW(options.Check(), ConfigError);
}

}  // namespace
}  // namespace eogs::mesh
