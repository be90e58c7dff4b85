// `eogs dsm --method tsdf|mesh` and `eogs mesh` as a user meets them, on a run folder with known
// geometry (box_run.h): the fused DSMs share the nadir DSM's grid and GeoTIFF conventions and
// come with a confidence raster; the PLY and glb vertices, moved back by the stated origin, land
// on the DSM; the glb passes the Khronos validator; the PLY read back is a 2-manifold without
// self-intersections; bad input is exit code 2 with a message naming the file or option.
#include "box_run.h"
#include "test_support.h"

#include "io/raster_io.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_cleanup.h"
#include "mesh/ply_io.h"

#include <gdal.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace eogs::dsm {
namespace {

namespace fs = std::filesystem;
using testing::kBoxCenterUtm;

class FusionCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    GDALAllRegister();
    dir_ = new test::TempDir;
    run_ = new fs::path(*dir_ / "run");
    testing::WriteBoxRun(*run_);
    const std::string tsdf = (*dir_ / "tsdf.tif").string();
    const auto r = test::RunEogs({"dsm", run_->string(), "-o", tsdf, "--method", "tsdf"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    tsdf_out_ = new std::string(r.out);
  }
  static void TearDownTestSuite() {
    delete run_;
    delete dir_;
  }
  // Checks that the top-surface vertices (away from the walls) lie on the TSDF DSM.
  static void ExpectOnDsm(const mesh::GeoMesh& m) {
    const io::GeoRaster dsm = io::ReadGeoRaster((*dir_ / "tsdf.tif").string());
    const std::vector<Eigen::Vector3d> normals = mesh::VertexNormals(m.mesh);
    int checked = 0;
    for (std::size_t i = 0; i < m.mesh.vertices.size(); i += 5) {
      const Eigen::Vector3d& p = m.mesh.vertices[i];
      const double x = p.x() - kBoxCenterUtm.x(), y = p.y() - kBoxCenterUtm.y();
      if (normals[i].z() < 0.95 || std::abs(x) > 30 || std::abs(y) > 30 ||
          testing::DistanceToBoxEdge(x, y) < 1.5) {
        continue;
      }
      const int col = static_cast<int>(std::floor((p.x() - dsm.geotransform[0]) / 0.5));
      const int row = static_cast<int>(std::floor((dsm.geotransform[3] - p.y()) / 0.5));
      ASSERT_NEAR(p.z(), dsm.data.at(0, row, col), 0.25) << x << " " << y;
      ++checked;
    }
    EXPECT_GT(checked, 1000);
  }
  static inline test::TempDir* dir_ = nullptr;
  static inline fs::path* run_ = nullptr;
  static inline std::string* tsdf_out_ = nullptr;
};

TEST_F(FusionCli, TsdfAndMeshDsmsShareTheNadirGridAndConventions) {
  const std::string nadir = (*dir_ / "nadir.tif").string();
  const std::string mesh = (*dir_ / "mesh_dsm.tif").string();
  ASSERT_EQ(test::RunEogs({"dsm", run_->string(), "-o", nadir}).exit_code, 0);
  const auto r = test::RunEogs({"dsm", run_->string(), "-o", mesh, "--method", "mesh"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("holes:"), std::string::npos) << r.out;  // the cleanup report
  const io::GeoRaster n = io::ReadGeoRaster(nadir);
  const io::GeoRaster t = io::ReadGeoRaster((*dir_ / "tsdf.tif").string());
  const io::GeoRaster m = io::ReadGeoRaster(mesh);
  for (const io::GeoRaster* p : {&t, &m}) {
    EXPECT_EQ(p->epsg, 32617);
    EXPECT_EQ(p->geotransform, n.geotransform);
    EXPECT_EQ(p->width(), n.width());
    EXPECT_EQ(p->height(), n.height());
    EXPECT_TRUE(p->has_file_nodata && std::isnan(p->file_nodata));
    EXPECT_EQ(p->metadata.at("EOGS_HEIGHT_REFERENCE"), n.metadata.at("EOGS_HEIGHT_REFERENCE"));
  }
  for (const std::string& path : {(*dir_ / "tsdf.tif").string(), mesh}) {
    EXPECT_EQ(test::ValidateAgainstSchema(path + ".json", "run_metadata.schema.json").exit_code, 0)
        << path;
  }
  const io::GeoRaster conf = io::ReadGeoRaster((*dir_ / "tsdf_confidence.tif").string());
  EXPECT_EQ(conf.geotransform, t.geotransform);
  EXPECT_EQ(conf.epsg, 32617);
  // Mesh DSM within 5 cm of the TSDF DSM on average where both are valid, away from the walls.
  double sum = 0;
  int count = 0;
  for (int row = 0; row < t.height(); ++row) {
    for (int col = 0; col < t.width(); ++col) {
      const double x = t.geotransform[0] + (col + 0.5) * 0.5 - kBoxCenterUtm.x();
      const double y = t.geotransform[3] - (row + 0.5) * 0.5 - kBoxCenterUtm.y();
      const float a = t.data.at(0, row, col), b = m.data.at(0, row, col);
      if (!std::isfinite(a) || !std::isfinite(b) || testing::DistanceToBoxEdge(x, y) < 1.5) {
        continue;
      }
      sum += std::abs(a - b);
      ++count;
    }
  }
  ASSERT_GT(count, 15000);
  EXPECT_LT(sum / count, 0.05);
}

TEST_F(FusionCli, PlyIsAManifoldOnTheDsmWithItsCleanupReport) {
  const std::string ply = (*dir_ / "mesh.ply").string();
  const auto r = test::RunEogs({"mesh", run_->string(), "-o", ply, "--progress"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("100 - done."), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("holes:"), std::string::npos) << r.out;
  const mesh::GeoMesh m = mesh::ReadPly(ply);
  EXPECT_EQ(m.epsg, 32617);
  ASSERT_EQ(m.mesh.colors.size(), m.mesh.vertices.size());
  const mesh::MeshTopology topo = mesh::InspectMesh(m.mesh);
  EXPECT_TRUE(topo.is_manifold);
  EXPECT_FALSE(topo.self_intersects);
  EXPECT_GE(topo.smallest_component_faces, mesh::MeshCleanupOptions{}.min_component_faces);
  ExpectOnDsm(m);
  EXPECT_EQ(test::ValidateAgainstSchema(ply + ".json", "mesh_metadata.schema.json").exit_code, 0);
  std::ifstream in(ply + ".json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["epsg"], 32617);
  EXPECT_EQ(j["origin_utm"], nlohmann::json({0.0, 0.0, 0.0}));
  EXPECT_EQ(j["fusion"]["mesh"]["cleanup"]["holes_after"]["count"], topo.num_boundary_cycles);
  EXPECT_EQ(j["faces"], m.mesh.num_faces());
}

TEST_F(FusionCli, GlbIsValidAndItsOriginPutsItOnTheDsm) {
  const std::string glb = (*dir_ / "mesh.glb").string();
  const auto r = test::RunEogs(
      {"mesh", run_->string(), "-o", glb, "--min-component-faces", "100", "--no-colour"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(glb + ".json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "glb");
  EXPECT_EQ(j["axes"], "x=east,y=up,z=-north");
  EXPECT_EQ(j["fusion"]["mesh"]["cleanup_options"]["min_component_faces"], 100);
  EXPECT_EQ(test::ValidateAgainstSchema(glb + ".json", "mesh_metadata.schema.json").exit_code, 0);
  const mesh::GeoMesh m = mesh::ReadGlb(glb);  // applies asset.extras' origin and axes
  EXPECT_TRUE(m.mesh.colors.empty());
  // The sidecar states the same origin as asset.extras.
  const Eigen::Vector3d origin(j["origin_utm"][0], j["origin_utm"][1], j["origin_utm"][2]);
  EXPECT_LT((origin - mesh::GltfOrigin(m.mesh)).norm(), 1.0 + 1e-6);
  ExpectOnDsm(m);

  const fs::path tools = test::SourceDir() / "build" / "node_tools";
  if (test::RunShell("command -v node >/dev/null").exit_code != 0 ||
      !fs::exists(tools / "node_modules" / "gltf-validator")) {
    GTEST_SKIP() << "node or the npm package gltf-validator is absent (scripts/install_deps.sh "
                    "installs it into build/node_tools)";
  }
  const test::CommandResult result = test::RunShell(
      "node " + (test::SourceDir() / "tests" / "support" / "gltf_validate.js").string() + " " +
      tools.string() + " " + glb);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("\"errors\":0,"), std::string::npos) << result.out;
}

TEST_F(FusionCli, BadInputIsExitTwoNamingTheFileOrOption) {
  const std::string out = (*dir_ / "bad.ply").string();
  // Missing run folder.
  const std::string missing = (*dir_ / "nowhere").string();
  auto r = test::RunEogs({"mesh", missing, "-o", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  // Wrong extension.
  r = test::RunEogs({"mesh", run_->string(), "-o", (*dir_ / "mesh.obj").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(".obj"), std::string::npos) << r.err;
  // An existing output (here: the confidence raster of a DSM) without --overwrite.
  r = test::RunEogs(
      {"dsm", run_->string(), "-o", (*dir_ / "tsdf.tif").string(), "--method", "tsdf"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  const std::string other = (*dir_ / "other.tif").string();
  std::ofstream((*dir_ / "other_confidence.tif").string()) << "precious";
  r = test::RunEogs({"dsm", run_->string(), "-o", other, "--method", "mesh"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("other_confidence.tif"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(other));
  // Shifts: a view the run does not have, a malformed entry, an unknown mode.
  const std::string shifts = (*dir_ / "shifts.json").string();
  std::ofstream(shifts) << R"({"VIEW_404": [1, 2]})";
  r = test::RunEogs({"mesh", run_->string(), "-o", out, "--shifts", shifts});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("VIEW_404"), std::string::npos) << r.err;
  std::ofstream(shifts) << R"({"VIEW_001": "east"})";
  r = test::RunEogs({"mesh", run_->string(), "-o", out, "--shifts", shifts});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(shifts), std::string::npos) << r.err;
  r = test::RunEogs({"mesh", run_->string(), "-o", out, "--shift-mode", "sideways"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shift-mode"), std::string::npos) << r.err;
  r = test::RunEogs({"mesh", run_->string(), "-o", out, "--voxel-size", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("voxel_m"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace eogs::dsm
