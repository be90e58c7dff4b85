// `eogs run` as a user meets it, end to end on a small synthetic scene made by `eogs synth`:
// every product written and listed in a report that validates; a re-run skips every stage and
// leaves the products untouched; a changed DSM option redoes only the stages after training; a
// killed run resumes its training from the checkpoint; bad arguments exit 2 and write nothing.
#include "test_support.h"

#include "io/raster_io.h"

#include <gdal.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace eogs {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// One synthetic scene for the suite: 64 m at 1 m GSD, 5 views (seconds to make).
class RunCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    GDALAllRegister();
    scene_dir_ = new test::TempDir();
    const auto r = test::RunEogs({"synth",
                                  "-o",
                                  (*scene_dir_ / "syn").string(),
                                  "--size-m",
                                  "64",
                                  "--gsd",
                                  "1",
                                  "--views",
                                  "5",
                                  "--seed",
                                  "3",
                                  "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete scene_dir_;
    scene_dir_ = nullptr;
  }

  static std::vector<std::string> Images() {
    std::vector<std::string> images;
    for (const auto& e : fs::directory_iterator(*scene_dir_ / "syn" / "images")) {
      if (e.path().extension() == ".ntf") images.push_back(e.path().string());
    }
    std::sort(images.begin(), images.end());
    return images;
  }
  static std::string Truth() { return (*scene_dir_ / "syn" / "truth" / "SYN_DSM.tif").string(); }

  // `eogs run` on the scene into `out` with a short training, plus `extra` arguments.
  static std::vector<std::string> RunArgs(const fs::path& out,
                                          const std::vector<std::string>& extra = {},
                                          const std::string& iterations = "40") {
    std::vector<std::string> args = {"run"};
    for (const std::string& image : Images()) args.push_back(image);
    const std::vector<std::string> common = {"-o",
                                             out.string(),
                                             "--height-range",
                                             "-30",
                                             "10",
                                             "--iterations",
                                             iterations,
                                             "--threads",
                                             "2",
                                             "--mode",
                                             "3pan"};
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  static std::map<std::string, std::string> StageStatus(const fs::path& out) {
    std::ifstream in(out / "run_report.json");
    const json report = json::parse(in);
    std::map<std::string, std::string> status;
    for (const json& s : report["stages"]) status[s["name"]] = s["status"];
    return status;
  }

  static test::TempDir* scene_dir_;
  test::TempDir dir_;
};

test::TempDir* RunCli::scene_dir_ = nullptr;

TEST_F(RunCli, WritesEveryProductAndAReportThatValidates) {
  const fs::path out = dir_ / "out";
  const auto r = test::RunEogs(RunArgs(out, {"--truth", Truth()}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"scene.json",
                           "train/model.ply",
                           "train/train_report.json",
                           "dsm.tif",
                           "dsm.tif.json",
                           "dsm_confidence.tif",
                           "dsm_nadir.tif",
                           "dsm_nadir.tif.json",
                           "mesh.ply",
                           "mesh.glb",
                           "mesh.glb.json",
                           "ortho.tif",
                           "eval/dsm_report.json",
                           "eval/dsm_nadir_report.json",
                           "eval/dsm_nadir_error.tif",
                           "run_report.json",
                           "run_state.json"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const auto valid = test::ValidateAgainstSchema(out / "run_report.json", "run_report.schema.json");
  EXPECT_EQ(valid.exit_code, 0) << valid.err;
  EXPECT_EQ(test::ValidateAgainstSchema(out / "scene.json", "scene.schema.json").exit_code, 0);

  std::ifstream in(out / "run_report.json");
  const json report = json::parse(in);
  ASSERT_EQ(report["stages"].size(), 6u);
  for (const json& s : report["stages"]) EXPECT_EQ(s["status"], "ran") << s["name"];
  // Every listed product exists; the DSM is scored against the generated truth.
  for (const json& p : report["products"]) {
    const fs::path path = fs::path(p["path"].get<std::string>()).is_absolute()
                              ? fs::path(p["path"].get<std::string>())
                              : out / p["path"].get<std::string>();
    EXPECT_TRUE(fs::exists(path)) << path;
  }
  ASSERT_EQ(report["scores"].size(), 2u);  // the TSDF and the nadir DSM
  for (const json& score : report["scores"]) {
    EXPECT_TRUE(std::isfinite(score["mae_m"].get<double>())) << score["dsm"];
    EXPECT_GT(score["completeness"].get<double>(), 0.3) << score["dsm"];
  }
  EXPECT_EQ(report["scores"][0]["dsm"], "dsm.tif");
  EXPECT_EQ(report["scores"][1]["dsm"], "dsm_nadir.tif");

  // The orthophoto lies on the DSM grid, in the scene's UTM zone, with 3 bands (3-PAN).
  const io::GeoRaster dsm = io::ReadGeoRaster((out / "dsm.tif").string());
  const io::GeoRaster nadir = io::ReadGeoRaster((out / "dsm_nadir.tif").string());
  EXPECT_EQ(nadir.geotransform, dsm.geotransform);
  const io::GeoRaster ortho = io::ReadGeoRaster((out / "ortho.tif").string());
  EXPECT_EQ(ortho.width(), dsm.width());
  EXPECT_EQ(ortho.height(), dsm.height());
  EXPECT_EQ(ortho.geotransform, dsm.geotransform);
  EXPECT_EQ(ortho.epsg, dsm.epsg);
  EXPECT_GT(dsm.epsg, 32600);
  EXPECT_EQ(ortho.bands(), 3);
  EXPECT_NE(r.out.find("MAE"), std::string::npos) << r.out;
}

TEST_F(RunCli, ARerunSkipsEveryStageAndAChangedCellSizeRedoesOnlyTheProducts) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(test::RunEogs(RunArgs(out)).exit_code, 0);
  const auto model_time = fs::last_write_time(out / "train" / "model.ply");
  const auto dsm_time = fs::last_write_time(out / "dsm_nadir.tif");

  const auto again = test::RunEogs(RunArgs(out));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const auto& [stage, status] : StageStatus(out)) EXPECT_EQ(status, "skipped") << stage;
  EXPECT_EQ(fs::last_write_time(out / "train" / "model.ply"), model_time);
  EXPECT_EQ(fs::last_write_time(out / "dsm_nadir.tif"), dsm_time);

  const auto coarser = test::RunEogs(RunArgs(out, {"--tr", "2"}));
  ASSERT_EQ(coarser.exit_code, 0) << coarser.err;
  auto status = StageStatus(out);
  EXPECT_EQ(status["prepare"], "skipped");
  EXPECT_EQ(status["train"], "skipped");
  EXPECT_EQ(status["dsm"], "ran");
  EXPECT_EQ(status["ortho"], "ran");
  EXPECT_EQ(status["mesh"], "ran");
  EXPECT_EQ(io::ReadGeoRaster((out / "dsm.tif").string()).geotransform[1], 2.0);
  EXPECT_EQ(io::ReadGeoRaster((out / "dsm_nadir.tif").string()).geotransform[1], 2.0);

  // --force redoes everything, training included.
  ASSERT_EQ(test::RunEogs(RunArgs(out, {"--tr", "2", "--force"})).exit_code, 0);
  status = StageStatus(out);
  for (const auto& [stage, s] : status) EXPECT_EQ(s, "ran") << stage;
}

TEST_F(RunCli, AKilledRunResumesItsTrainingFromTheCheckpoint) {
  const fs::path out = dir_ / "out";
  std::vector<std::string> args = RunArgs(out, {"--checkpoint-every", "5", "-q"}, "120");
  // Start the run, wait for its first checkpoint, kill it hard.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<char*> argv;
    const std::string binary = test::EogsBinary().string();
    argv.push_back(const_cast<char*>(binary.c_str()));
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int null_fd = ::open("/dev/null", O_WRONLY);
    ::dup2(null_fd, 1);
    ::dup2(null_fd, 2);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  const fs::path checkpoint = out / "train" / "checkpoint.bin";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  int wstatus = 0;
  bool exited = false;
  while (!fs::exists(checkpoint) && std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &wstatus, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &wstatus, 0);
  }
  ASSERT_TRUE(WIFSIGNALED(wstatus)) << "the run ended before it could be killed";
  ASSERT_TRUE(fs::exists(checkpoint));
  EXPECT_FALSE(fs::exists(out / "train" / "model.ply"));

  const auto resumed = test::RunEogs(args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const auto status = StageStatus(out);
  EXPECT_EQ(status.at("prepare"), "skipped");
  EXPECT_EQ(status.at("train"), "resumed");
  std::ifstream in(out / "train" / "train_report.json");
  const json train_report = json::parse(in);
  EXPECT_EQ(train_report["iterations"], 120);
  EXPECT_GT(train_report["start_iteration"].get<int>(), 0);
}

TEST_F(RunCli, BadArgumentsExitTwoAndWriteNothing) {
  const fs::path out = dir_ / "out";
  auto r = test::RunEogs({"run", "-o", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("IMAGES"), std::string::npos) << r.err;

  r = test::RunEogs(
      {"run", (dir_ / "missing.ntf").string(), "-o", out.string(), "--iterations", "10"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.ntf"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "scene.json"));

  r = test::RunEogs(RunArgs(out, {"--cls", Truth()}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--truth"), std::string::npos) << r.err;

  std::ofstream(dir_ / "a_file") << "x";
  r = test::RunEogs(RunArgs(dir_ / "a_file"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace eogs
