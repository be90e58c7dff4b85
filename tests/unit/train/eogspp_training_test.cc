// The EOGS++ additions of the training loop on the synthetic scene: opacity reset, early
// stopping, the flow pointing correction, learn-wv, and resuming with all of them.
#include "synthetic_scene.h"
#include "test_support.h"

#include "splat/gaussian_model.h"
#include "train/checkpoint.h"
#include "train/trained_run.h"
#include "train/trainer.h"

#include <Eigen/Dense>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace eogs::train {
namespace {

using Json = nlohmann::json;
using ::testing::HasSubstr;

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<Json> ReadLog(const std::filesystem::path& path) {
  std::vector<Json> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(Json::parse(line));
  return lines;
}

TrainOptions ShortOptions(int iterations) {
  TrainOptions o;
  o.iterations = iterations;
  o.shadow_start_iteration = 5;
  o.consistency_start_iteration = 5;
  o.threads = 2;
  o.seed = 42;
  return o;
}

// Runs `options` on `state` and calls `at(iteration)` after each iteration's bookkeeping.
void RunWithHook(const TrainingScene& scene,
                 const TrainOptions& options,
                 const std::filesystem::path& dir,
                 TrainState* state,
                 const std::function<void(int)>& at) {
  TrainControl control;
  control.run_dir = dir.string();
  control.progress = [&](double fraction, const std::string&) {
    at(static_cast<int>(std::lround(fraction * options.iterations)));
    return true;
  };
  RunIterations(scene, options, control, state);
}

TEST(OpacityReset, CapsOpacityAndZeroesItsMomentsAfterTheStep) {
  TrainOptions reset = ShortOptions(12);
  reset.opacity_reset_interval = 10;
  reset.opacity_reset_value = 0.008;
  TrainOptions plain = reset;
  plain.opacity_reset_interval = 0;
  const TrainingScene scene = testing::SyntheticScene(reset);
  test::TempDir a, b;
  TrainState with = InitialTrainState(scene, reset);
  TrainState without = InitialTrainState(scene, plain);
  TrainState with_at_10, without_at_10;
  RunWithHook(scene, reset, a.path(), &with, [&](int it) {
    if (it == 10) with_at_10 = with;
  });
  RunWithHook(scene, plain, b.path(), &without, [&](int it) {
    if (it == 10) without_at_10 = without;
  });
  ASSERT_EQ(with_at_10.iteration, 10);
  // Without the reset some opacities exceed the value by iteration 10 ...
  const float cap = static_cast<float>(std::log(0.008 / 0.992));
  const auto& logits = without_at_10.model.opacity_logits;
  EXPECT_GT(*std::max_element(logits.begin(), logits.end()), cap);
  // ... with it none does, and the opacity group's moments are zero (its step count kept).
  const auto& reset_logits = with_at_10.model.opacity_logits;
  EXPECT_LE(*std::max_element(reset_logits.begin(), reset_logits.end()), cap);
  const AdamState<float>& opacity_adam = with_at_10.gaussian_adam[kOpacity];
  EXPECT_TRUE(std::all_of(opacity_adam.first_moment().begin(),
                          opacity_adam.first_moment().end(),
                          [](float m) { return m == 0.0f; }));
  EXPECT_TRUE(std::all_of(opacity_adam.second_moment().begin(),
                          opacity_adam.second_moment().end(),
                          [](float v) { return v == 0.0f; }));
  EXPECT_EQ(opacity_adam.step(), without_at_10.gaussian_adam[kOpacity].step());
  // Every other group and the opacities below the cap are untouched.
  EXPECT_EQ(with_at_10.model.means, without_at_10.model.means);
  EXPECT_EQ(with_at_10.model.features, without_at_10.model.features);
  EXPECT_EQ(with_at_10.model.log_scales, without_at_10.model.log_scales);
  EXPECT_EQ(with_at_10.model.quats, without_at_10.model.quats);
  for (int g : {kMeans, kFeatures, kScaling, kRotation})
    EXPECT_EQ(with_at_10.gaussian_adam[g].second_moment(),
              without_at_10.gaussian_adam[g].second_moment());
  for (std::size_t i = 0; i < logits.size(); ++i)
    EXPECT_EQ(reset_logits[i], std::min(logits[i], cap)) << i;
}

// METHOD §5.5 replayed on the logged photometric losses with checks every `window` iterations:
// the iteration at which training stops (0 if none up to the log's end), and the check that set
// the best. `cycle` 0: the first check at which `patience` checks in a row brought no strictly
// lower window mean; `cycle` > 0 (train.early_stop_at_cycle_end with resets every `cycle`): the
// first iteration before a reset at which the counter stands at `patience` or more.
struct ReplayedStop {
  int stop_iteration = 0, best_iteration = 0;
};

ReplayedStop ReplayEarlyStopping(const std::vector<Json>& log,
                                 int window,
                                 int patience,
                                 int cycle = 0) {
  ReplayedStop r;
  double best = std::numeric_limits<double>::infinity();
  int counter = 0;
  for (int it = 1; it <= static_cast<int>(log.size()) && !r.stop_iteration; ++it) {
    if (it % window == 0) {
      double sum = 0;
      for (int k = it - window; k < it; ++k) sum += log[k]["loss"]["photometric"].get<double>();
      if (sum / window < best) {
        best = sum / window;
        r.best_iteration = it;
        counter = 0;
      } else {
        ++counter;
      }
    }
    if (counter >= patience && (cycle == 0 || (it + 1) % cycle == 0)) r.stop_iteration = it;
  }
  return r;
}

TEST(EarlyStoppingTraining, StopsWithTinyPatienceAndReportsWhy) {
  test::TempDir dir;
  TrainOptions o = ShortOptions(400);
  o.early_stop_patience = 3;
  o.early_stop_check_every = 2;
  const TrainingScene scene = testing::SyntheticScene(o);
  TrainControl control;
  control.run_dir = dir.path().string();
  const TrainReport r = Train(scene, o, control);
  ASSERT_TRUE(r.early_stopped);
  EXPECT_LT(r.iterations, 400);
  EXPECT_EQ(r.iterations % 2, 0);
  // The stop iteration is the first check at which 3 checks in a row brought no strictly lower
  // 2-iteration mean.
  const std::vector<Json> log = ReadLog(dir / "train_log.jsonl");
  ASSERT_EQ(static_cast<int>(log.size()), r.iterations);
  const ReplayedStop expected = ReplayEarlyStopping(log, 2, 3);
  const int best_it = expected.best_iteration;
  EXPECT_EQ(r.iterations, expected.stop_iteration);
  EXPECT_EQ(r.best_check_iteration, best_it);
  const Json report = Json::parse(ReadBytes(dir / "train_report.json"));
  EXPECT_EQ(report["iterations"], r.iterations);
  EXPECT_TRUE(report["stop"]["early_stopped"].get<bool>());
  EXPECT_EQ(report["stop"]["iteration"], r.iterations);
  EXPECT_EQ(report["stop"]["best_check_iteration"], best_it);
  EXPECT_THAT(report["stop"]["reason"].get<std::string>(), HasSubstr("early stopping"));
  // The final (not the best) parameters are written.
  EXPECT_TRUE(std::filesystem::exists(dir / "model.ply"));
}

// early_stop_at_cycle_end: the exhausted patience stops training only at the last iteration
// before an opacity reset, later than the reference's rule would on the same losses.
TEST(EarlyStoppingTraining, AtCycleEndStopsJustBeforeTheNextReset) {
  test::TempDir dir;
  TrainOptions o = ShortOptions(400);
  o.early_stop_patience = 3;
  o.early_stop_check_every = 2;
  o.opacity_reset_interval = 25;
  o.early_stop_at_cycle_end = true;
  const TrainingScene scene = testing::SyntheticScene(o);
  TrainControl control;
  control.run_dir = dir.path().string();
  const TrainReport r = Train(scene, o, control);
  ASSERT_TRUE(r.early_stopped);
  EXPECT_EQ((r.iterations + 1) % 25, 0) << r.iterations;
  const std::vector<Json> log = ReadLog(dir / "train_log.jsonl");
  ASSERT_EQ(static_cast<int>(log.size()), r.iterations);
  const ReplayedStop expected = ReplayEarlyStopping(log, 2, 3, 25);
  EXPECT_EQ(r.iterations, expected.stop_iteration);
  EXPECT_EQ(r.best_check_iteration, expected.best_iteration);
  // The reference's rule on the same losses stops earlier, at the check that exhausts the
  // patience.
  const ReplayedStop at_check = ReplayEarlyStopping(log, 2, 3);
  ASSERT_GT(at_check.stop_iteration, 0);
  EXPECT_LT(at_check.stop_iteration, r.iterations);  // 20 and 24 here
  EXPECT_THAT(r.stop_reason, HasSubstr("end of its opacity-reset cycle (iteration " +
                                       std::to_string(r.iterations) + ")"));
}

// early_stop_check_every = 0: a check at the end of every epoch, whose window holds each
// training view exactly once; replayed on the log as above.
TEST(EarlyStoppingTraining, EpochChecksAverageEveryViewOnce) {
  test::TempDir dir;
  TrainOptions o = ShortOptions(400);
  o.early_stop_patience = 2;
  o.early_stop_check_every = 0;
  const TrainingScene scene = testing::SyntheticScene(o);
  const int n = static_cast<int>(scene.views.size());
  ASSERT_GE(n, 2);
  TrainControl control;
  control.run_dir = dir.path().string();
  const TrainReport r = Train(scene, o, control);
  ASSERT_TRUE(r.early_stopped);
  EXPECT_EQ(r.iterations % n, 0);
  const std::vector<Json> log = ReadLog(dir / "train_log.jsonl");
  ASSERT_EQ(static_cast<int>(log.size()), r.iterations);
  for (int it = n; it <= r.iterations; it += n) {
    std::set<std::string> views;
    for (int k = it - n; k < it; ++k) views.insert(log[k]["view"].get<std::string>());
    EXPECT_EQ(static_cast<int>(views.size()), n) << "the window ending at " << it;
  }
  const ReplayedStop expected = ReplayEarlyStopping(log, n, 2);
  EXPECT_EQ(r.iterations, expected.stop_iteration);
  EXPECT_EQ(r.best_check_iteration, expected.best_iteration);
  EXPECT_THAT(r.stop_reason, HasSubstr("an epoch (" + std::to_string(n) + " views)"));
}

TEST(EarlyStoppingTraining, ReportSaysWhenTheIterationsRanOut) {
  test::TempDir dir;
  TrainOptions o = ShortOptions(6);
  const TrainingScene scene = testing::SyntheticScene(o);
  TrainControl control;
  control.run_dir = dir.path().string();
  const TrainReport r = Train(scene, o, control);
  EXPECT_FALSE(r.early_stopped);
  const Json report = Json::parse(ReadBytes(dir / "train_report.json"));
  EXPECT_FALSE(report["stop"]["early_stopped"].get<bool>());
  EXPECT_THAT(report["stop"]["reason"].get<std::string>(), HasSubstr("train.iterations (6)"));
}

TEST(FlowTraining, ShiftsAreLoggedAndWrittenIntoCameras) {
  test::TempDir dir;
  TrainOptions o = ShortOptions(40);
  o.flow_estimator = "dis";
  o.flow_start_iteration = 20;
  const TrainingScene scene = testing::SyntheticScene(o, 64);
  TrainControl control;
  control.run_dir = dir.path().string();
  const TrainReport r = Train(scene, o, control);
  const std::vector<Json> log = ReadLog(dir / "train_log.jsonl");
  ASSERT_EQ(log.size(), 40u);
  EXPECT_FALSE(log[19].contains("flow_shift_px"));  // iteration 20: not yet
  ASSERT_TRUE(log[20].contains("flow_shift_px"));
  EXPECT_EQ(log[20]["flow_shift_px"].size(), 2u);
  EXPECT_GT(log[20]["time_ms"]["flow"].get<double>(), 0);
  EXPECT_GT(r.phase_ms.flow, 0);
  const Json cameras = Json::parse(ReadBytes(dir / "cameras.json"));
  for (const Json& v : cameras["views"]) {
    ASSERT_TRUE(v.contains("flow_shift_px")) << v["name"];
    EXPECT_GT(v["flow_shift_iteration"].get<int>(), 20);
  }
  const TrainedRun run = LoadTrainedRun(dir.path().string());
  ASSERT_EQ(run.flow_shifts.size(), 3u);
  EXPECT_EQ(run.flow_shifts[0].dx_px, cameras["views"][0]["flow_shift_px"][0].get<double>());
}

// With train.image_downsample = k the flow runs on the reduced training rasters; the logs and
// cameras.json give its shifts in the manifest camera's pixels, k times the training pixels.
// The same synthetic scene trained with the option at 1 and at 2 (here it only changes the
// units: the scene is built directly, not reduced) must write shifts that differ by 2×.
TEST(FlowTraining, ShiftsOfReducedRastersAreWrittenInFullResolutionPixels) {
  std::map<int, Json> cameras, log_line;
  for (int k : {1, 2}) {
    test::TempDir dir;
    TrainOptions o = ShortOptions(30);
    o.flow_estimator = "dis";
    o.flow_start_iteration = 20;
    o.image_downsample = k;
    const TrainingScene scene = testing::SyntheticScene(o, 64);
    TrainControl control;
    control.run_dir = dir.path().string();
    Train(scene, o, control);
    cameras[k] = Json::parse(ReadBytes(dir / "cameras.json"));
    log_line[k] = ReadLog(dir / "train_log.jsonl").back();
  }
  ASSERT_TRUE(log_line[1].contains("flow_shift_px"));
  for (int a = 0; a < 2; ++a) {
    EXPECT_DOUBLE_EQ(log_line[2]["flow_shift_px"][a].get<double>(),
                     2 * log_line[1]["flow_shift_px"][a].get<double>());
    for (std::size_t v = 0; v < cameras[1]["views"].size(); ++v) {
      const double full = cameras[1]["views"][v]["flow_shift_px"][a].get<double>();
      EXPECT_NE(full, 0.0);
      EXPECT_DOUBLE_EQ(cameras[2]["views"][v]["flow_shift_px"][a].get<double>(), 2 * full);
    }
  }
}

// 40 iterations on the 3-view synthetic scene with DIS flow from iteration 20 and the given
// flow_frame, written to `dir`; returns the scene.
TrainingScene TrainWithFlowFrame(const std::string& frame,
                                 const std::filesystem::path& dir,
                                 double smoothing = 1.0) {
  TrainOptions o = ShortOptions(40);
  o.flow_estimator = "dis";
  o.flow_start_iteration = 20;
  o.flow_frame = frame;
  o.flow_smoothing = smoothing;
  TrainingScene scene = testing::SyntheticScene(o, 64);
  TrainControl control;
  control.run_dir = dir.string();
  Train(scene, o, control);
  return scene;
}

TEST(FlowTraining, TheAnchorViewGetsNoShift) {
  test::TempDir dir;
  const TrainingScene scene = TrainWithFlowFrame("first_view", dir.path());
  int anchor_lines = 0, shifted_lines = 0;
  for (const Json& line : ReadLog(dir / "train_log.jsonl")) {
    if (line["iteration"].get<int>() <= 20) continue;
    if (line["view"] == scene.views[0].name) {
      ++anchor_lines;
      EXPECT_FALSE(line.contains("flow_shift_px")) << line.dump();
    } else {
      shifted_lines += line.contains("flow_shift_px");
    }
  }
  EXPECT_GT(anchor_lines, 0);
  EXPECT_EQ(shifted_lines, 20 - anchor_lines);
  const TrainedRun run = LoadTrainedRun(dir.path().string());
  EXPECT_EQ(run.flow_shifts[0].iteration, 0);  // never estimated
  EXPECT_GT(run.flow_shifts[1].iteration, 20);
}

// flow_smoothing 0.25 in the free frame: every accepted visit is warped by the view's running
// estimate s ← s + 0.25·(e − s), s = e at the view's first accepted visit (replayed from the log).
TEST(FlowTraining, SmoothingWarpsByEachViewsRunningEstimate) {
  test::TempDir dir;
  TrainWithFlowFrame("free", dir.path(), 0.25);
  std::map<std::string, std::array<double, 2>> running;
  int checked = 0, smoothed = 0;
  for (const Json& line : ReadLog(dir / "train_log.jsonl")) {
    if (!line.contains("flow_shift_px")) continue;
    const std::string name = line["view"].get<std::string>();
    ASSERT_TRUE(line.contains("flow_estimate_px")) << line.dump();
    const auto estimate = line["flow_estimate_px"].get<std::array<double, 2>>();
    const auto applied = line["flow_shift_px"].get<std::array<double, 2>>();
    if (!line["flow_accepted"].get<bool>()) {
      running.erase(name);
      EXPECT_EQ(applied, estimate);
      continue;
    }
    const auto previous = running.find(name);
    std::array<double, 2> s = estimate;
    if (previous != running.end()) {
      for (int a = 0; a < 2; ++a)
        s[a] = previous->second[a] + 0.25 * (estimate[a] - previous->second[a]);
      smoothed += std::abs(s[0] - estimate[0]) + std::abs(s[1] - estimate[1]) > 1e-6;
    }
    running[name] = s;
    for (int a = 0; a < 2; ++a) {
      EXPECT_NEAR(applied[a], s[a], 1e-9);
      EXPECT_NEAR(line["flow_smoothed_px"][a].get<double>(), s[a], 1e-9);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 20);
  EXPECT_GT(smoothed, 10);  // the later visits are warped by something other than their estimate
}

// flow_frame "mean": every applied shift is the view's estimate minus the mean of the views'
// latest accepted estimates, the current one included (replayed from the log).
TEST(FlowTraining, TheMeanFrameTakesTheCommonShiftOut) {
  test::TempDir dir;
  const TrainingScene scene = TrainWithFlowFrame("mean", dir.path());
  std::map<std::string, std::array<double, 2>> latest;
  int checked = 0;
  for (const Json& line : ReadLog(dir / "train_log.jsonl")) {
    if (!line.contains("flow_estimate_px")) continue;
    const auto estimate = line["flow_estimate_px"].get<std::array<double, 2>>();
    const auto applied = line["flow_shift_px"].get<std::array<double, 2>>();
    if (!line["flow_accepted"].get<bool>()) {
      latest.erase(line["view"].get<std::string>());
      EXPECT_EQ(applied, estimate);
      continue;
    }
    latest[line["view"].get<std::string>()] = estimate;
    std::array<double, 2> mean{0, 0};
    for (const auto& [name, e] : latest)
      mean[0] += e[0] / latest.size(), mean[1] += e[1] / latest.size();
    EXPECT_NEAR(applied[0], estimate[0] - mean[0], 1e-9);
    EXPECT_NEAR(applied[1], estimate[1] - mean[1], 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

// flow_frame "scene": the applied shifts are the estimates minus J_v·t, t the least-squares world
// translation of the views' latest accepted estimates, the current one included (replayed from
// the log).
TEST(FlowTraining, TheSceneFrameTakesTheCommonTranslationOut) {
  test::TempDir dir;
  const TrainingScene scene = TrainWithFlowFrame("scene", dir.path());
  std::map<std::string, Eigen::Matrix<double, 2, 3>> jacobians;
  for (const TrainingView& view : scene.views) {
    Eigen::Matrix<double, 2, 3> j;
    j.row(0) = view.camera.A.row(0) * (0.5 * view.camera.width);
    j.row(1) = view.camera.A.row(1) * (0.5 * view.camera.height);
    jacobians[view.name] = j;
  }
  std::map<std::string, Eigen::Vector2d> latest;
  int checked = 0;
  for (const Json& line : ReadLog(dir / "train_log.jsonl")) {
    if (!line.contains("flow_estimate_px")) continue;
    const std::string name = line["view"].get<std::string>();
    const auto estimate = line["flow_estimate_px"].get<std::array<double, 2>>();
    const auto applied = line["flow_shift_px"].get<std::array<double, 2>>();
    if (!line["flow_accepted"].get<bool>()) {
      latest.erase(name);
      EXPECT_EQ(applied, estimate);
      continue;
    }
    latest[name] = Eigen::Vector2d(estimate[0], estimate[1]);
    Eigen::MatrixXd j(2 * latest.size(), 3);
    Eigen::VectorXd e(2 * latest.size());
    int k = 0;
    for (const auto& [view, value] : latest) {
      j.middleRows<2>(2 * k) = jacobians.at(view);
      e.segment<2>(2 * k) = value;
      ++k;
    }
    const Eigen::Vector3d t = j.completeOrthogonalDecomposition().solve(e);
    const Eigen::Vector2d expected = latest[name] - jacobians.at(name) * t;
    EXPECT_NEAR(applied[0], expected.x(), 1e-6);
    EXPECT_NEAR(applied[1], expected.y(), 1e-6);
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

TEST(LearnWv, RecoversAKnownCameraOffset) {
  // The ground-truth model with frozen Gaussians (all Gaussian learning rates 0): the target of
  // view 1 is rendered through its camera, but the camera handed to training is off by
  // (+0.06, −0.04) normalised units (about (+1.0, −0.6) px). learn-wv must learn the opposite.
  TrainOptions o = ShortOptions(150);
  o.shadow_start_iteration = 1000;
  o.consistency_start_iteration = 1000;
  o.learn_wv = true;
  o.learn_wv_start_iteration = 0;
  o.lr_position = o.lr_features = o.lr_opacity = o.lr_scaling = o.lr_rotation = 0;
  o.weight_opacity = 0;
  TrainingScene scene = testing::SyntheticScene(o, 48);
  scene.views[1].camera.b[0] += 0.06;
  scene.views[1].camera.b[1] -= 0.04;
  TrainState state = InitialTrainState(scene, o);
  state.model = testing::GroundTruthModel(scene.scale_m);
  state.num_initial = state.model.size();
  const int values_per_gaussian[kNumGroups] = {3, 3, 1, 3, 4};  // means .. rotations, d = 3
  for (int g = 0; g < kNumGroups; ++g)
    state.gaussian_adam[g] = AdamState<float>(values_per_gaussian[g] * state.model.size());
  test::TempDir dir;
  TrainControl control;
  control.run_dir = dir.path().string();
  RunIterations(scene, o, control, &state);
  EXPECT_NEAR(state.camera_offsets[1][0], -0.06, 0.01);
  EXPECT_NEAR(state.camera_offsets[1][1], 0.04, 0.01);
  EXPECT_NEAR(state.camera_offsets[0][0], 0.0, 0.01);
  EXPECT_NEAR(state.camera_offsets[2][1], 0.0, 0.01);
}

TEST(EogsppTraining, ResumedRunWithEveryAdditionEqualsUninterruptedRun) {
  test::TempDir full, resumed;
  TrainOptions o = ShortOptions(40);
  o.opacity_reset_interval = 10;
  o.early_stop_patience = 50;
  o.early_stop_check_every = 2;
  o.flow_estimator = "dis";
  o.flow_start_iteration = 15;
  o.flow_frame = "mean";  // the applied shifts depend on every view's stored estimate
  o.learn_wv = true;
  o.learn_wv_start_iteration = 15;
  o.checkpoint_every = 25;
  const TrainingScene scene = testing::SyntheticScene(o, 64);
  TrainControl c1;
  c1.run_dir = full.path().string();
  Train(scene, o, c1);
  ASSERT_TRUE(std::filesystem::exists(full / "checkpoint.bin"));
  TrainState at_25;
  LoadCheckpoint((full / "checkpoint.bin").string(), scene, &at_25);
  EXPECT_EQ(at_25.iteration, 25);
  EXPECT_GT(at_25.flow_shifts[0].iteration + at_25.flow_shifts[1].iteration +
                at_25.flow_shifts[2].iteration,
            0);
  EXPECT_GT(at_25.camera_offset_adam[0].step() + at_25.camera_offset_adam[1].step() +
                at_25.camera_offset_adam[2].step(),
            0);
  EXPECT_TRUE(std::isfinite(at_25.early_stopping.best));
  TrainControl c2;
  c2.run_dir = resumed.path().string();
  c2.resume_from = full.path().string();
  Train(scene, o, c2);
  EXPECT_EQ(ReadBytes(full / "model.ply"), ReadBytes(resumed / "model.ply"));
  EXPECT_EQ(ReadBytes(full / "cameras.json"), ReadBytes(resumed / "cameras.json"));
  // Determinism with every addition on: a second uninterrupted run gives the same bytes.
  test::TempDir again;
  TrainControl c3;
  c3.run_dir = again.path().string();
  TrainOptions no_checkpoint = o;
  no_checkpoint.checkpoint_every = 0;
  Train(scene, no_checkpoint, c3);
  EXPECT_EQ(ReadBytes(full / "model.ply"), ReadBytes(again / "model.ply"));
}

}  // namespace
}  // namespace eogs::train
