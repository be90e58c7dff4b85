#include "train/trainer.h"

#include "synthetic_scene.h"
#include "test_support.h"

#include "splat/gaussian_model.h"
#include "train/checkpoint.h"
#include "train/trained_run.h"
#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

namespace eogs::train {
namespace {

using ::testing::HasSubstr;

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Short schedule with every term switched on early, so a few dozen iterations cover them all.
TrainOptions ShortOptions(int iterations) {
  TrainOptions o;
  o.iterations = iterations;
  o.shadow_start_iteration = 5;
  o.consistency_start_iteration = 5;
  o.threads = 2;
  o.seed = 42;
  return o;
}

TEST(Trainer, InitialStateFollowsMethod) {
  const TrainOptions o = ShortOptions(1);
  const TrainingScene scene = testing::SyntheticScene(o);
  const TrainState s = InitialTrainState(scene, o);
  // N_drawn = floor(0.13·8·12³) = 1797; the kept share is the 1.1× box's share of [−1, 1]³:
  // 1.76 × 1.76 × (1.1 · 5/12) / 8, i.e. about 319 Gaussians.
  const double expected = 1797 * 1.76 * 1.76 * (1.1 * 5.0 / 12.0) / 8.0;
  EXPECT_NEAR(static_cast<double>(s.model.size()), expected, 5 * std::sqrt(expected));
  EXPECT_EQ(s.num_initial, s.model.size());
  EXPECT_NEAR(splat::Sigmoid(s.model.opacity_logits[0]), 0.01, 1e-6);
  EXPECT_NEAR(splat::FeatureToColour(s.model.features[5]), 1.1, 1e-6);
  EXPECT_EQ(s.model.quats[0], 1.0f);
  EXPECT_GT(s.spatial_lr_scale, 1.0);
  EXPECT_LT(s.spatial_lr_scale, 4.0);
  ASSERT_EQ(s.appearances.size(), 3u);
  EXPECT_EQ(s.appearances[0].in_shadow[0], 0.05);
}

TEST(Trainer, PhotometricLossFallsAndPruningRuns) {
  test::TempDir dir;
  TrainOptions o = ShortOptions(150);
  const TrainingScene scene = testing::SyntheticScene(o);
  TrainControl control;
  control.run_dir = dir.path().string();
  const TrainReport r = Train(scene, o, control);
  EXPECT_EQ(r.iterations, 150);
  EXPECT_LT(r.photometric_last, 0.7 * r.photometric_first)
      << r.photometric_first << " -> " << r.photometric_last;
  EXPECT_LT(r.num_final, r.num_initial);  // pruning at logit −6 removed some
  EXPECT_GT(r.final_losses.consistency_pixels, 0);
  EXPECT_GT(r.final_losses.shadow_entropy, 0);
  // One log line per iteration with the terms and the phase times.
  std::ifstream log(dir / "train_log.jsonl");
  std::string line, last;
  int lines = 0;
  while (std::getline(log, line)) {
    ++lines;
    last = line;
  }
  EXPECT_EQ(lines, 150);
  const auto j = nlohmann::json::parse(last);
  EXPECT_EQ(j["iteration"], 150);
  EXPECT_TRUE(j["loss"].contains("colour_consistency"));
  EXPECT_TRUE(j["time_ms"].contains("sun_forward"));
  const auto report = nlohmann::json::parse(ReadBytes(dir / "train_report.json"));
  EXPECT_EQ(report["iterations"], 150);
  EXPECT_GT(report["peak_rss_bytes"].get<double>(), 0);
}

// A state for the opacity schedule tests: opacities frozen (no learning, no sparsity loss),
// every third Gaussian at opacity 0.5 and the others at the initial 0.01; translucency pruning
// below 0.05 after a delay of 2 iterations (from the start and after a reset); a reset caps
// the opacities at 0.02.
struct FrozenOpacities {
  explicit FrozenOpacities(TrainOptions base) : o(std::move(base)) {
    o.lr_opacity = 1e-12;
    o.weight_opacity = 0;
    o.prune_translucent_below = 0.05;
    o.prune_translucent_after = 2;
    o.prune_translucent_after_reset = 2;
    o.opacity_reset_value = 0.02;  // a reset leaves every Gaussian below the threshold
    scene = testing::SyntheticScene(o);
    fresh = InitialTrainState(scene, o);
    for (std::size_t g = 0; g < fresh.model.size(); g += 3, ++opaque)
      fresh.model.opacity_logits[g] = 0.0f;
    control.run_dir = dir.path().string();
  }
  // The state after `iterations` from `fresh` with `run`'s schedule.
  TrainState RunTo(TrainOptions run, int iterations) {
    TrainState s = fresh;
    run.iterations = iterations;
    RunIterations(scene, run, control, &s);
    return s;
  }
  test::TempDir dir;
  TrainOptions o;
  TrainingScene scene;
  TrainState fresh;
  std::size_t opaque = 0;
  TrainControl control;
};

// Translucency pruning: nothing beyond the logit −6 rule up to prune_translucent_after, then
// every Gaussian below prune_translucent_below goes; an opacity reset restarts the delay
// (prune_translucent_after_reset).
TEST(Trainer, TranslucencyPruningStartsAfterItsDelay) {
  FrozenOpacities f(ShortOptions(1));
  TrainOptions& o = f.o;
  const TrainState& fresh = f.fresh;
  const std::size_t opaque = f.opaque;
  // Gaussians left after `iterations` (the last one prunes too, but neither steps nor resets).
  auto count_after = [&](int iterations, int reset_interval) {
    TrainOptions run = o;
    run.opacity_reset_interval = reset_interval;
    return f.RunTo(run, iterations).model.size();
  };
  EXPECT_EQ(count_after(2, 0), fresh.model.size());  // iterations 1, 2: not yet
  EXPECT_EQ(count_after(3, 0), opaque);              // iteration 3 > 2: the 0.01 ones go
  // Pruned at 3, then reset to 0.02 at 3: iteration 4 is the first after the reset, so the
  // reset Gaussians stay (counting from the start they would all go).
  EXPECT_EQ(count_after(4, 3), opaque);
  // The delay after a reset is its own option: with 10, the reset Gaussians are still there at
  // 6 (more than 2 after the reset at 3), and the delay from the start is unchanged.
  o.prune_translucent_after_reset = 10;
  EXPECT_EQ(count_after(6, 3), opaque);
  EXPECT_EQ(count_after(3, 0), opaque);
  o.prune_translucent_below = 0;  // off (the reference): nothing is pruned
  EXPECT_EQ(count_after(5, 0), fresh.model.size());
}

// The one reset after the shadows start (opacity_reset_after_shadows): at shadow_start + N,
// capping every opacity, and restarting the translucency pruning's delay like a periodic one.
TEST(Trainer, OpacityResetAfterShadowsComesOnceAtItsIteration) {
  TrainOptions base = ShortOptions(1);
  base.shadow_start_iteration = 1;
  base.consistency_start_iteration = 1;
  FrozenOpacities f(base);
  const std::size_t opaque = f.opaque;
  auto run_to = [&](int iterations, int after_shadows) {
    TrainOptions run = f.o;
    run.opacity_reset_after_shadows = after_shadows;
    return f.RunTo(run, iterations);
  };
  const auto max_opacity = [](const TrainState& s) {
    float m = -1e30f;
    for (float l : s.model.opacity_logits) m = std::max(m, l);
    return splat::Sigmoid(m);
  };
  // Reset after iteration 1 + 2 = 3; iterations 4 and 5 are within the pruning delay.
  const TrainState reset = run_to(5, 2);
  EXPECT_EQ(reset.model.size(), opaque);  // the 0.01 ones went at 3, before the reset
  EXPECT_NEAR(max_opacity(reset), 0.02, 1e-4);
  // Without it the opaque ones keep 0.5 ...
  EXPECT_NEAR(max_opacity(run_to(5, 0)), 0.5, 1e-4);
  // ... and with it at 1 + 3 = 4 (the last iteration of a 4-iteration run) nothing is reset.
  EXPECT_NEAR(max_opacity(run_to(4, 3)), 0.5, 1e-4);
}

TEST(Trainer, SameSeedAndThreadsGiveSameBytes) {
  test::TempDir a, b;
  const TrainOptions o = ShortOptions(30);
  const TrainingScene scene = testing::SyntheticScene(o);
  TrainControl ca, cb;
  ca.run_dir = a.path().string();
  cb.run_dir = b.path().string();
  Train(scene, o, ca);
  Train(scene, o, cb);
  EXPECT_EQ(ReadBytes(a / "model.ply"), ReadBytes(b / "model.ply"));
  EXPECT_EQ(ReadBytes(a / "cameras.json"), ReadBytes(b / "cameras.json"));
  TrainOptions other = o;
  other.seed = 43;
  test::TempDir c;
  TrainControl cc;
  cc.run_dir = c.path().string();
  Train(scene, other, cc);
  EXPECT_NE(ReadBytes(a / "model.ply"), ReadBytes(c / "model.ply"));
}

TEST(Trainer, ResumedRunEqualsUninterruptedRun) {
  test::TempDir full, resumed;
  TrainOptions o = ShortOptions(30);
  o.checkpoint_every = 17;  // one checkpoint, at iteration 17 (after shadows/consistency start)
  const TrainingScene scene = testing::SyntheticScene(o);
  TrainControl c1;
  c1.run_dir = full.path().string();
  Train(scene, o, c1);
  ASSERT_TRUE(std::filesystem::exists(full / "checkpoint.bin"));
  TrainControl c2;
  c2.run_dir = resumed.path().string();
  c2.resume_from = full.path().string();
  const TrainReport r = Train(scene, o, c2);
  EXPECT_EQ(r.start_iteration, 17);
  EXPECT_EQ(ReadBytes(full / "model.ply"), ReadBytes(resumed / "model.ply"));
  EXPECT_EQ(ReadBytes(full / "cameras.json"), ReadBytes(resumed / "cameras.json"));
  // The log of the resumed run holds every iteration once.
  std::ifstream log(resumed / "train_log.jsonl");
  int lines = 0;
  for (std::string line; std::getline(log, line);) ++lines;
  EXPECT_EQ(lines, 30);
}

// Densification grows the model, is reported, and a resume between two densifications (the
// screen-gradient statistics in the checkpoint) gives the uninterrupted run's bytes.
TEST(Trainer, DensificationGrowsTheModelAndResumesExactly) {
  test::TempDir plain, full, resumed;
  TrainOptions o = ShortOptions(30);
  const TrainingScene scene = testing::SyntheticScene(o);
  TrainControl c0;
  c0.run_dir = plain.path().string();
  const TrainReport without = Train(scene, o, c0);
  o.densify_from_iteration = 5;
  o.densify_every = 10;
  o.densify_until_iteration = 25;
  o.densify_grad_threshold = 1e-9;  // every visible Gaussian, to exercise both branches
  o.checkpoint_every = 15;          // between the densifications at 10 and 20
  TrainControl c1;
  c1.run_dir = full.path().string();
  const TrainReport with = Train(scene, o, c1);
  EXPECT_GT(with.num_cloned + with.num_split, 0u);
  EXPECT_GT(with.num_final, without.num_final);
  TrainControl c2;
  c2.run_dir = resumed.path().string();
  c2.resume_from = full.path().string();
  const TrainReport r = Train(scene, o, c2);
  EXPECT_EQ(r.start_iteration, 15);
  EXPECT_EQ(ReadBytes(full / "model.ply"), ReadBytes(resumed / "model.ply"));
}

TEST(Trainer, ResumeKeepsTheCheckpointsOptionsAndRefusesOthers) {
  test::TempDir full, resumed;
  TrainOptions o = ShortOptions(12);
  o.checkpoint_every = 6;
  o.lr_opacity = 0.04;
  const TrainingScene scene = testing::SyntheticScene(o);
  TrainControl c1;
  c1.run_dir = full.path().string();
  Train(scene, o, c1);
  // The stored options, with the three a resume may change taken from the request.
  TrainOptions request = ShortOptions(20);
  request.lr_opacity = 0.05;
  request.threads = 1;
  request.checkpoint_every = 0;
  const TrainOptions effective = ResumedTrainOptions(full.path().string(), request);
  EXPECT_EQ(effective.lr_opacity, 0.04);
  EXPECT_EQ(effective.iterations, 20);
  EXPECT_EQ(effective.threads, 1);
  EXPECT_EQ(effective.checkpoint_every, 0);
  EXPECT_EQ(ResumeConflicts(effective, o), std::vector<std::string>{});
  EXPECT_EQ(ResumeConflicts(request, o), std::vector<std::string>{"lr_opacity"});
  // Train refuses options that are not the checkpoint's, naming the first that differs.
  TrainControl c2;
  c2.run_dir = resumed.path().string();
  c2.resume_from = full.path().string();
  try {
    Train(scene, request, c2);
    ADD_FAILURE() << "resumed with other options";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'train.lr_opacity' is 0.05 here but 0.04"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(Train(scene, effective, c2).iterations, 20);
}

TEST(Checkpoint, RejectsOtherScenesAndForeignFiles) {
  test::TempDir dir;
  TrainOptions o = ShortOptions(1);
  TrainingScene scene = testing::SyntheticScene(o);
  const TrainState s = InitialTrainState(scene, o);
  const std::string path = (dir / "checkpoint.bin").string();
  SaveCheckpoint(s, o, scene, path);
  TrainState loaded;
  const TrainOptions lo = LoadCheckpoint(path, scene, &loaded);
  EXPECT_EQ(lo.seed, 42u);
  EXPECT_EQ(loaded.model.means, s.model.means);
  EXPECT_EQ(loaded.rng.SaveState(), s.rng.SaveState());
  scene.views[1].name = "other";
  try {
    LoadCheckpoint(path, scene, &loaded);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("other training views"));
  }
  std::ofstream(dir / "bad.bin") << "not a checkpoint";
  EXPECT_THROW(LoadCheckpoint((dir / "bad.bin").string(), scene, &loaded), InputError);
  EXPECT_THROW(ReadCheckpointOptions((dir / "bad.bin").string()), InputError);
  EXPECT_THROW(ReadCheckpointOptions((dir / "missing.bin").string()), InputError);
  // The header alone gives the options back.
  EXPECT_EQ(TrainOptionsJson(ReadCheckpointOptions(path)), TrainOptionsJson(o));
}

TEST(TrainedRun, PlyRoundTripAndLoad) {
  test::TempDir dir;
  const TrainOptions o = ShortOptions(3);
  TrainingScene scene = testing::SyntheticScene(o);
  scene.center_utm = Eigen::Vector3d(435000, 3355000, 0);
  scene.epsg = 32617;
  TrainControl control;
  control.run_dir = dir.path().string();
  Train(scene, o, control);
  const std::string ply = ReadBytes(dir / "model.ply");
  EXPECT_THAT(ply, HasSubstr("comment utm_offset_m 435000 3355000 0"));
  EXPECT_THAT(ply, HasSubstr("property float f_dc_0"));
  EXPECT_THAT(ply, HasSubstr("property float rot_3"));
  const TrainedRun run = LoadTrainedRun(dir.path().string());
  EXPECT_EQ(run.view_names.size(), 3u);
  EXPECT_EQ(run.options.iterations, 3);
  EXPECT_DOUBLE_EQ(run.scale_m, 12.0);
  EXPECT_FALSE(run.manifest.has_value());
  ASSERT_GT(run.model.size(), 100u);
  EXPECT_EQ(run.model.feature_dim, 3);
  EXPECT_EQ(&run.AppearanceFor("synthetic_1"), &run.appearances[1]);
  EXPECT_EQ(&run.AppearanceFor("nadir"), &run.test_appearance);
  const AppearanceRender r = RenderWithAppearance(run,
                                                  scene.views[0].camera,
                                                  Eigen::Vector3d(0.4, -0.3, 1.0) / 12.0,
                                                  run.AppearanceFor("synthetic_0"));
  EXPECT_EQ(r.shaded.channels(), 3);
  EXPECT_EQ(r.altitude_m.width(), 32);
  splat::GaussianModel back = ReadGaussianPly((dir / "model.ply").string(), 12.0);
  WriteGaussianPly(back, 12.0, scene.center_utm, scene.epsg, (dir / "again.ply").string());
  const splat::GaussianModel again = ReadGaussianPly((dir / "again.ply").string(), 12.0);
  for (std::size_t i = 0; i < back.means.size(); ++i)
    EXPECT_NEAR(again.means[i], back.means[i], 1e-6);
}

}  // namespace
}  // namespace eogs::train
