// `eogs dsm` and `eogs render` as a user meets them: outputs on a small run folder, and exit
// code 2 with a message naming the file on bad input (missing run folder, missing model.ply,
// existing output without --overwrite, unknown view, method not available).
#include "test_support.h"
#include "tiny_run.h"

#include "io/raster_io.h"

#include <gdal.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace eogs::dsm {
namespace {

namespace fs = std::filesystem;

class DsmCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { GDALAllRegister(); }
  void SetUp() override { testing::WriteTinyRun(run_); }
  test::TempDir dir_;
  fs::path run_ = dir_ / "run";
};

TEST_F(DsmCli, WritesTheDsmAndItsSidecar) {
  const std::string out = (dir_ / "dsm.tif").string();
  const auto r = test::RunEogs({"dsm", run_.string(), "-o", out, "--cell-size", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out + ".json"));
  const io::GeoRaster dsm = io::ReadGeoRaster(out);
  EXPECT_EQ(dsm.epsg, 32617);
  EXPECT_DOUBLE_EQ(dsm.geotransform[1], 1.0);
  // The Gaussian at the scene centre (3 m, opaque) stands out of the −5 m background.
  const int col = static_cast<int>((435100.0 - dsm.geotransform[0]) / 1.0);
  const int row = static_cast<int>((dsm.geotransform[3] - 3354200.0) / 1.0);
  EXPECT_GT(dsm.data.at(0, row, col), 0.0f);
  EXPECT_LT(dsm.data.at(0, 2, 2), -4.0f);  // corner: background
  EXPECT_EQ(test::ValidateAgainstSchema(out + ".json", "run_metadata.schema.json").exit_code, 0);
}

TEST_F(DsmCli, RefusesToClobberWithoutOverwrite) {
  const std::string out = (dir_ / "dsm.tif").string();
  std::ofstream(out) << "precious";
  const auto r = test::RunEogs({"dsm", run_.string(), "-o", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(out), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  std::ifstream in(out);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
  EXPECT_EQ(test::RunEogs({"dsm", run_.string(), "-o", out, "--overwrite"}).exit_code, 0);
}

TEST_F(DsmCli, MissingRunFolderOrModelIsExitTwoNamingTheFile) {
  const std::string missing = (dir_ / "nowhere").string();
  auto r = test::RunEogs({"dsm", missing, "-o", (dir_ / "a.tif").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  fs::remove(run_ / "model.ply");
  r = test::RunEogs({"dsm", run_.string(), "-o", (dir_ / "b.tif").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((run_ / "model.ply").string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "b.tif"));
}

TEST_F(DsmCli, BadOptionsAreExitTwo) {
  const std::string out = (dir_ / "c.tif").string();
  auto r = test::RunEogs({"dsm", run_.string(), "-o", out, "--method", "lidar"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--method=lidar"), std::string::npos) << r.err;
  r = test::RunEogs({"dsm", run_.string(), "-o", out, "--cell-size", "0"});
  EXPECT_EQ(r.exit_code, 2);
  r = test::RunEogs({"dsm", run_.string(), "-o", out, "--bounds", "10", "0", "0", "10"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--bounds"), std::string::npos) << r.err;
  r = test::RunEogs({"dsm", run_.string(), "-o", (dir_ / "no/dir/d.tif").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DsmCli, RenderWritesEveryProduct) {
  const std::string prefix = (dir_ / "nadir").string();
  const auto r = test::RunEogs({"render", run_.string(), "--view", "nadir", "-o", prefix});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* what : {"image", "altitude", "shadow", "opacity"}) {
    EXPECT_TRUE(fs::exists(prefix + "_" + what + ".tif")) << what;
  }
  const io::GeoRaster alt = io::ReadGeoRaster(prefix + "_altitude.tif");
  EXPECT_EQ(alt.epsg, 32617);  // the nadir render is georeferenced
  EXPECT_DOUBLE_EQ(alt.geotransform[0], 435100.0 - 64);
  const std::string view = (dir_ / "view").string();
  const auto p = test::RunEogs({"render",
                                run_.string(),
                                "--view",
                                "VIEW_001",
                                "-o",
                                view,
                                "--what",
                                "image,opacity",
                                "--format",
                                "PNG",
                                "--progress"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_NE(p.err.find("0...10...20...30...40...50...60...70...80...90...100 - done."),
            std::string::npos)
      << p.err;
  EXPECT_TRUE(fs::exists(view + "_image.png"));
  EXPECT_TRUE(fs::exists(view + "_opacity.png"));
  EXPECT_FALSE(fs::exists(view + "_altitude.tif"));
  const io::GeoRaster png = io::ReadGeoRaster(view + "_image.png");
  EXPECT_EQ(png.bands(), 3);
  EXPECT_EQ(png.width(), 64);
}

TEST_F(DsmCli, RenderBadInputIsExitTwo) {
  const std::string prefix = (dir_ / "x").string();
  auto r = test::RunEogs({"render", run_.string(), "--view", "VIEW_404", "-o", prefix});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("VIEW_001"), std::string::npos) << r.err;  // lists the views
  std::ofstream(prefix + "_image.tif") << "x";
  r = test::RunEogs({"render", run_.string(), "--view", "nadir", "-o", prefix});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(prefix + "_image.tif"), std::string::npos) << r.err;
  r = test::RunEogs(
      {"render", (dir_ / "none").string(), "--view", "nadir", "-o", (dir_ / "y").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("model.ply"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace eogs::dsm
