#include "io/scene_manifest.h"

#include "test_support.h"

#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

namespace eogs::io {
namespace {

using testing::HasSubstr;

SceneManifest ExampleManifest() {
  SceneManifest m;
  m.eogs_version = "test";
  m.frame = {
      17, true, 32617, {435000.5, 3354000.25, 0}, 247.5, {-0.7, -0.7, -0.11}, {0.7, 0.7, 0.13}};
  m.height_range = {-28.0, 31.5, "tie_points", 812, 1.0, 99.0, 3.0};
  ManifestView v;
  v.name = "JAX_068_001_RGB";
  v.image_path = "/data/JAX_068_001_RGB.tif";
  v.width = 800;
  v.height = 750;
  v.bands = 3;
  v.bit_depth = 8;
  v.rpc_source = "geotiff_rpc_tags";
  v.rpc_path = v.image_path;
  v.rpc.line_off = 375.5;
  v.rpc.line_num[3] = -1.25e-3;
  v.rpc.samp_den[0] = 1;
  v.rpc.line_den[0] = 1;
  v.sun = {131.2, 61.7, "json"};
  v.acquisition_time = "2015-01-02T16:00:00Z";
  v.split = "train";
  v.camera.A << 400.1, 2.3, -1.5, -3.1, -380.7, 2.2, 0, 0, 247.5;
  v.camera.b << 0.01, -0.02, 0;
  v.camera.width = 800;
  v.camera.height = 750;
  v.fit_residual = {0.031, 0.12};
  v.sun_camera = v.camera;
  v.sun_direction_world << 0.001, -0.002, 0.004;
  v.pointing_correction = PointingCorrection{1.25, -36.5, 0.21, 340};
  m.views.push_back(v);
  m.nadir.A << 0, 1, 0, 1, 0, 0, 0, 0, 247.5;
  m.nadir.width = 800;
  m.nadir.height = 750;
  return m;
}

TEST(SceneManifest, RoundTripsEveryFieldAndValidatesAgainstSchema) {
  test::TempDir tmp;
  const auto path = (tmp / "scene.json").string();
  const SceneManifest m = ExampleManifest();
  WriteSceneManifest(m, path);
  const SceneManifest r = ReadSceneManifest(path);
  ASSERT_EQ(r.views.size(), 1u);
  EXPECT_EQ(r.frame.epsg, 32617);
  EXPECT_EQ(r.frame.center_utm, m.frame.center_utm);
  EXPECT_EQ(r.height_range.num_points, 812);
  EXPECT_EQ(r.views[0].camera.A, m.views[0].camera.A);
  EXPECT_EQ(r.views[0].rpc.line_num, m.views[0].rpc.line_num);
  EXPECT_EQ(r.views[0].split, "train");
  ASSERT_TRUE(r.views[0].pointing_correction.has_value());
  EXPECT_EQ(r.views[0].pointing_correction->row_px, -36.5);
  EXPECT_EQ(r.nadir.A, m.nadir.A);
  const auto v = test::ValidateAgainstSchema(path, "scene.schema.json");
  EXPECT_EQ(v.exit_code, 0) << v.err;
}

TEST(SceneManifest, MissingFieldNamesTheFieldAndTheFile) {
  test::TempDir tmp;
  const auto path = (tmp / "scene.json").string();
  WriteSceneManifest(ExampleManifest(), path);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto pos = text.find("\"scale_m\"");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 9, "\"scale_x\"");
  std::ofstream(path) << text;
  try {
    ReadSceneManifest(path);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("frame.scale_m"));
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
  EXPECT_NE(test::ValidateAgainstSchema(path, "scene.schema.json").exit_code, 0);
}

TEST(SceneManifest, WriteIntoMissingFolderFailsCleanly) {
  EXPECT_THROW(WriteSceneManifest(ExampleManifest(), "/nonexistent_dir_eogs/scene.json"), IoError);
}

}  // namespace
}  // namespace eogs::io
