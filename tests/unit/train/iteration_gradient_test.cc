// The gradient that one whole training iteration applies (every term of METHOD §4 at once:
// photometric L1 + D-SSIM through colour correction and the shadow map, shadow entropy, view
// consistency on the perturbed camera, opacity sparsity; backward through the main, sun and
// perturbed renders) against central finite differences of the iteration's total loss.
//
// Black box, through the public trainer: the gradient is read back from one Adam step with
// fresh moments and an eps far above |g| (step = lr·g/(|g| + eps) ≈ (lr/eps)·g), and the loss
// from the iteration's LossTerms::total for a perturbed copy of the same state (same view,
// background and perturbation draws). So the glue between the FD-tested pieces is checked too:
// a term added with the wrong sign or weight, a gradient written to the wrong buffer, or a
// render left out of the backward would all fail here.
#include "synthetic_scene.h"
#include "test_support.h"

#include "train/trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <vector>

namespace eogs::train {
namespace {

constexpr int kWarmup = 40;        // iterations before the checked one (a formed surface)
constexpr double kReadGain = 1e3;  // lr / eps of the read-back step
constexpr double kAdamEps = 1e10;  // ≫ |g|, so the step is linear in g

TrainOptions CheckedOptions(int iterations) {
  TrainOptions o;
  o.iterations = iterations;
  o.shadow_start_iteration = 0;  // every term active from iteration 1
  o.consistency_start_iteration = 0;
  o.consistency_tolerance_m = 5.0;  // a mask that is not empty on the small scene
  o.threads = 2;
  o.seed = 7;
  return o;
}

// The total loss of iteration state.iteration + 1 (the last one: no step is taken).
double IterationLoss(const TrainingScene& scene, TrainState state, const std::string& dir) {
  TrainOptions o = CheckedOptions(state.iteration + 1);
  TrainControl control;
  control.run_dir = dir;
  const TrainReport report = RunIterations(scene, o, control, &state);
  return report.final_losses.total;
}

// dL/dθ of iteration state.iteration + 1, per Gaussian group, from one linear Adam step.
std::vector<std::vector<float>> IterationGradient(const TrainingScene& scene,
                                                  TrainState state,
                                                  const std::string& dir) {
  TrainOptions o = CheckedOptions(state.iteration + 2);  // +1 steps, +2 is the stepless last
  o.adam_eps = kAdamEps;
  const double lr = kReadGain * kAdamEps;
  o.lr_position = lr / state.spatial_lr_scale;
  o.lr_features = o.lr_opacity = o.lr_scaling = o.lr_rotation = lr;
  splat::GaussianModel before = state.model;
  for (int g = 0; g < kNumGroups; ++g) {
    const std::size_t n = GroupParams(before, static_cast<GaussianGroup>(g)).size();
    state.gaussian_adam[g].Restore(std::vector<float>(n, 0.0f), std::vector<float>(n, 0.0f), 0);
  }
  o.prune_opacity_logit = -1e9;  // keep every Gaussian so indices still match
  TrainControl control;
  control.run_dir = dir;
  RunIterations(scene, o, control, &state);
  std::vector<std::vector<float>> grads(kNumGroups);
  for (int g = 0; g < kNumGroups; ++g) {
    const auto group = static_cast<GaussianGroup>(g);
    const std::vector<float>& p0 = GroupParams(before, group);
    const std::vector<float>& p1 = GroupParams(state.model, group);
    grads[g].resize(p0.size());
    for (std::size_t i = 0; i < p0.size(); ++i)
      grads[g][i] = static_cast<float>(-(static_cast<double>(p1[i]) - p0[i]) / kReadGain);
  }
  return grads;
}

TEST(IterationGradient, MatchesFiniteDifferencesOfTheTotalLoss) {
  test::TempDir temp;
  const TrainOptions warm = CheckedOptions(kWarmup);
  const TrainingScene scene = testing::SyntheticScene(warm);
  TrainState state = InitialTrainState(scene, warm);
  TrainControl control;
  control.run_dir = (temp.path() / "warm").string();
  std::filesystem::create_directories(control.run_dir);
  RunIterations(scene, warm, control, &state);
  ASSERT_EQ(state.iteration, kWarmup);

  const std::string dir = (temp.path() / "check").string();
  std::filesystem::create_directories(dir);
  const std::vector<std::vector<float>> analytic = IterationGradient(scene, state, dir);
  const double base = IterationLoss(scene, state, dir);
  ASSERT_TRUE(std::isfinite(base));

  struct Group {
    GaussianGroup group;
    const char* name;
    double step;
  };
  const Group groups[] = {{kMeans, "means", 2e-4},
                          {kFeatures, "features", 2e-3},
                          {kOpacity, "opacity_logits", 2e-3},
                          {kScaling, "log_scales", 2e-3}};
  std::mt19937 rng(3);
  int checked = 0, skipped = 0;
  double worst = 0;
  double sum_an = 0, sum_nn = 0;  // least-squares slope of analytic on numeric, normalised
  for (const Group& g : groups) {
    const std::vector<float>& a = analytic[g.group];
    const float group_max = *std::max_element(
        a.begin(), a.end(), [](float x, float y) { return std::abs(x) < std::abs(y); });
    // The parameters with the largest gradients (where float noise matters least).
    std::vector<std::size_t> order(a.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return std::abs(a[x]) > std::abs(a[y]);
    });
    order.resize(std::min<std::size_t>(order.size(), 24));
    for (std::size_t i : order) {
      auto loss_at = [&](double delta) {
        TrainState s = state;
        GroupParams(s.model, g.group)[i] += static_cast<float>(delta);
        return IterationLoss(scene, s, dir);
      };
      const double full = (loss_at(g.step) - loss_at(-g.step)) / (2 * g.step);
      const double half = (loss_at(0.5 * g.step) - loss_at(-0.5 * g.step)) / g.step;
      if (std::abs(full - half) > 0.05 * std::max(std::abs(half), 1e-3 * std::abs(group_max))) {
        ++skipped;  // a support or mask boundary inside the step: not differentiable there
        continue;
      }
      ++checked;
      const double denom = std::max(
          {std::abs(half), std::abs(static_cast<double>(a[i])), 1e-2 * std::abs(group_max)});
      const double error = std::abs(a[i] - half) / denom;
      worst = std::max(worst, error);
      sum_an += a[i] / denom * (half / denom);
      sum_nn += (half / denom) * (half / denom);
      // L1's kinks over many pixels and float renders leave scatter on single parameters
      // (measured: ratios 0.96..1.04 on most, up to 11 % on a small log-scale gradient, and
      // which parameter depends on the machine's float rounding); a wrong sign, weight or a
      // render left out is far outside (no sun backward: 0.65).
      EXPECT_LE(error, 0.15) << g.name << "[" << i << "] analytic " << a[i] << " numeric " << half;
    }
  }
  const double slope = sum_an / sum_nn;
  std::printf(
      "[ iteration gradient ] %d parameters checked (worst relative error %.3f, slope of analytic "
      "on numeric %.4f), %d skipped (a boundary inside the step)\n",
      checked,
      worst,
      slope,
      skipped);
  EXPECT_GE(checked, 30);
  // No bias over all checked parameters: a term with a wrong weight shows here even when each
  // parameter stays inside its scatter bound.
  EXPECT_NEAR(slope, 1.0, 0.02);
}

}  // namespace
}  // namespace eogs::train
