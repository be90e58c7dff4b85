// `eogs train` as a user runs it: a short run on a cropped JAX_068 scene writes the model, the
// cameras, the log and the report; --resume continues a checkpoint to the same bytes; a bad
// config or flag exits 2 with a message naming the key and the file.
#include "jax_manifest.h"
#include "test_support.h"

#include <gdal.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace eogs::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class TrainCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Jax068Dir().empty()) GTEST_SKIP() << "JAX_068 data not found under " << DataDir();
    GDALAllRegister();
    train::testing::MakeCroppedJaxManifest(Jax068Dir(), tmp_ / "scene", 64, 2, 12.0);
    scene_ = (tmp_ / "scene/scene.json").string();
  }
  std::vector<std::string> ShortRun(const std::string& out) const {
    return {"train",
            scene_,
            "-o",
            out,
            "--iterations",
            "30",
            "--set",
            "train.shadow_start_iteration=10",
            "--set",
            "train.consistency_start_iteration=10",
            "--threads",
            "2",
            "--checkpoint-every",
            "20",
            "--progress"};
  }
  TempDir tmp_;
  std::string scene_;
};

TEST_F(TrainCli, ShortRunWritesOutputsAndResumeGivesTheSameModel) {
  const fs::path run = tmp_ / "run";
  const CommandResult r = RunEogs(ShortRun(run.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("100 - done."));
  EXPECT_THAT(r.out, HasSubstr("trained 30 iterations"));
  for (const char* f :
       {"model.ply", "cameras.json", "train_log.jsonl", "train_report.json", "checkpoint.bin"})
    EXPECT_TRUE(fs::exists(run / f)) << f;
  const auto report = nlohmann::json::parse(ReadBytes(run / "train_report.json"));
  EXPECT_EQ(report["options"]["iterations"], 30);
  EXPECT_EQ(report["options"]["shadow_start_iteration"], 10);
  EXPECT_EQ(report["scaling"]["rule"], "divide_by_255");
  EXPECT_EQ(report["scene"]["epsg"], 32617);
  EXPECT_THAT(ReadBytes(run / "model.ply"), HasSubstr("comment utm_offset_m 436207."));

  std::vector<std::string> resume = ShortRun((tmp_ / "resumed").string());
  resume.push_back("--resume");
  resume.push_back(run.string());
  const CommandResult r2 = RunEogs(resume);
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_THAT(r2.out, HasSubstr("(10 this run)"));
  EXPECT_EQ(ReadBytes(run / "model.ply"), ReadBytes(tmp_ / "resumed/model.ply"));
  EXPECT_EQ(ReadBytes(run / "cameras.json"), ReadBytes(tmp_ / "resumed/cameras.json"));

  // --resume alone trains with the checkpoint's options (the shadows from 10, not the
  // preset's 500), says so, and gives the same model.
  const CommandResult r3 = RunEogs({"train",
                                    scene_,
                                    "-o",
                                    (tmp_ / "resumed_bare").string(),
                                    "--iterations",
                                    "30",
                                    "--threads",
                                    "2",
                                    "--resume",
                                    run.string()});
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  EXPECT_THAT(r3.out, HasSubstr("effective options (resumed from " + run.string() + "): {"));
  EXPECT_THAT(r3.out, HasSubstr("\"shadow_start_iteration\":10"));
  EXPECT_EQ(ReadBytes(run / "model.ply"), ReadBytes(tmp_ / "resumed_bare/model.ply"));

  // An option the checkpoint was not trained with is refused: the scene would be loaded for
  // another training (here 3-PAN targets under a model trained on RGB).
  std::vector<std::string> changed = resume;
  changed[3] = (tmp_ / "resumed_3pan").string();
  changed.insert(changed.end(), {"--mode", "3pan"});
  const CommandResult r4 = RunEogs(changed);
  EXPECT_EQ(r4.exit_code, 2);
  EXPECT_THAT(r4.err,
              HasSubstr("train.mode (\"3pan\" here, \"rgb\" in the checkpoint); drop those "
                        "options"));
  EXPECT_FALSE(fs::exists(tmp_ / "resumed_3pan/model.ply"));
}

TEST_F(TrainCli, EogsppPresetPrintsItsOptionsAndReportsTheStop) {
  const fs::path run = tmp_ / "pp";
  const CommandResult r = RunEogs({"train",
                                   scene_,
                                   "-o",
                                   run.string(),
                                   "--preset",
                                   "eogspp",
                                   "--iterations",
                                   "30",
                                   "--set",
                                   "train.flow_start_iteration=10",
                                   "--set",
                                   "train.early_stop_patience=2",
                                   "--set",
                                   "train.early_stop_check_every=1",
                                   "--threads",
                                   "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("effective options (preset eogspp): {"));
  EXPECT_THAT(r.out, HasSubstr("\"flow_estimator\":\"dis\""));
  EXPECT_THAT(r.out, HasSubstr("\"opacity_reset_interval\":3000"));
  EXPECT_THAT(r.out, HasSubstr("\"mode\":\"3pan\""));
  EXPECT_THAT(r.out, HasSubstr("stopped: "));
  const auto report = nlohmann::json::parse(ReadBytes(run / "train_report.json"));
  EXPECT_EQ(report["options"]["flow_estimator"], "dis");
  EXPECT_EQ(report["options"]["early_stop_patience"], 2);
  EXPECT_EQ(report["stop"]["iteration"], report["iterations"]);
  EXPECT_TRUE(report["stop"].contains("reason"));
}

// The preset stops at the end of the opacity-reset cycle once the patience has run out (a short
// reset interval here, so that the deferred stop falls inside the run).
TEST_F(TrainCli, EogsppPresetStopsAtTheEndOfTheResetCycle) {
  const fs::path run = tmp_ / "pp_cycle";
  const CommandResult r = RunEogs({"train",
                                   scene_,
                                   "-o",
                                   run.string(),
                                   "--preset",
                                   "eogspp",
                                   "--iterations",
                                   "30",
                                   "--set",
                                   "train.flow_start_iteration=10",
                                   "--set",
                                   "train.early_stop_patience=2",
                                   "--set",
                                   "train.early_stop_check_every=1",
                                   "--set",
                                   "train.opacity_reset_interval=20",
                                   "--threads",
                                   "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"early_stop_at_cycle_end\":true"));
  EXPECT_THAT(r.out,
              HasSubstr("then trained to the end of its opacity-reset cycle (iteration 19)"));
  const auto report = nlohmann::json::parse(ReadBytes(run / "train_report.json"));
  EXPECT_EQ(report["iterations"], 19);
  EXPECT_EQ(report["stop"]["iteration"], report["iterations"]);
  EXPECT_TRUE(report["stop"]["early_stopped"].get<bool>());
}

TEST_F(TrainCli, BadConfigAndFlagsExitTwoNamingTheKey) {
  const fs::path cfg = tmp_ / "bad.json";
  std::ofstream(cfg) << R"({"schema_version": "1.0", "train": {"weight_opacty": 0.2}})";
  CommandResult r =
      RunEogs({"train", scene_, "-o", (tmp_ / "x").string(), "--train-config", cfg.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("'train.weight_opacty'"));
  EXPECT_THAT(r.err, HasSubstr(cfg.string()));
  EXPECT_FALSE(fs::exists(tmp_ / "x" / "model.ply"));
  r = RunEogs({"train", scene_, "-o", (tmp_ / "x").string(), "--set", "train.lambda_dssim=2"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("'train.lambda_dssim' must be in [0, 1], got 2"));
  r = RunEogs({"train", scene_, "-o", (tmp_ / "x").string(), "--mode", "rgbn"});
  EXPECT_EQ(r.exit_code, 2);
  r = RunEogs({"train",
               scene_,
               "-o",
               (tmp_ / "x").string(),
               "--set",
               "train.mode=3pan",
               "--set",
               "train.pan_from_rgb=luma"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("'train.pan_from_rgb'"));
}

}  // namespace
}  // namespace eogs::test
