// The EOGS training loop (METHOD §5.1): one training view per iteration in random epochs;
// main render, sun render and shadow mapping (iteration > shadow_start_iteration), colour
// correction and in-shadow factor, photometric loss, view consistency on a perturbed camera
// (iteration > consistency_start_iteration), opacity sparsity and shadow entropy; backward
// through every render; Adam on the Gaussians and on the view's appearance (not on the last
// iteration); pruning of Gaussians with opacity logit < prune_opacity_logit with their Adam
// state. Deterministic for a seed and a thread count.
//
// Files written into the run folder (all atomically, except the append-only log):
//   train_log.jsonl     one JSON object per iteration: iteration, view, loss terms, Gaussian
//                       count, time per phase in ms
//   checkpoint.bin      every checkpoint_every iterations (train/checkpoint.h)
//   model.ply           the final model, standard 3DGS PLY (train/trained_run.h)
//   cameras.json        the learned per-view appearance
//   train_report.json   options, scene, scaling, iterations, wall/phase times, peak memory,
//                       final losses
#pragma once

#include "splat/gaussian_model.h"
#include "train/adam.h"
#include "train/appearance.h"
#include "train/rng.h"
#include "train/train_options.h"
#include "train/training_scene.h"
#include "util/progress.h"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace eogs::train {

// Parameter groups of the Gaussian optimiser, in checkpoint order.
enum GaussianGroup { kMeans = 0, kFeatures, kOpacity, kScaling, kRotation, kNumGroups };

// Everything that evolves during training; a checkpoint stores exactly this.
struct TrainState {
  int iteration = 0;  // completed iterations
  splat::GaussianModel model;
  std::array<AdamState<float>, kNumGroups> gaussian_adam;
  std::vector<ViewAppearance> appearances;        // one per training view
  std::vector<AdamState<double>> colour_adam;     // per view: matrix then bias
  std::vector<AdamState<double>> in_shadow_adam;  // per view: γ (stepped only with shadows on)
  Rng rng;
  std::vector<int> view_stack;    // views left in the current epoch
  std::uint64_t num_initial = 0;  // N_init of the opacity sparsity term
  double spatial_lr_scale = 1;
};

// Loss terms of one iteration (0 when inactive).
struct LossTerms {
  double total = 0;
  double photometric = 0;
  double l1 = 0;
  double ssim = 0;
  double opacity = 0;
  double shadow_entropy = 0;
  double altitude_consistency_m = 0;
  double colour_consistency = 0;
  std::int64_t consistency_pixels = 0;
};

// Wall time per phase, milliseconds (summed over iterations in a report).
struct PhaseTimes {
  double main_forward = 0;
  double main_backward = 0;
  double sun_forward = 0;
  double sun_backward = 0;
  double perturbed_forward = 0;
  double perturbed_backward = 0;
  double losses = 0;     // appearance, shadow lookup, photometric, consistency, regularisers
  double optimizer = 0;  // Adam steps and pruning
  std::map<std::string, double> AsMap() const;
};

struct TrainReport {
  int iterations = 0;       // completed
  int start_iteration = 0;  // completed before this run (resume)
  double wall_time_s = 0;   // this run
  PhaseTimes phase_ms;      // this run, summed
  std::int64_t peak_rss_bytes = 0;
  std::uint64_t num_initial = 0;
  std::uint64_t num_final = 0;
  LossTerms final_losses;
  // Mean photometric loss over the first and the last 10% of this run's iterations.
  double photometric_first = 0;
  double photometric_last = 0;
};

struct TrainControl {
  std::string run_dir;         // output folder (created if missing)
  std::string resume_from;     // a run folder holding checkpoint.bin, "" = fresh start
  std::string scene_manifest;  // path recorded in the report (for LoadTrainedRun), may be ""
  util::ProgressFn progress;   // fraction of the iterations; false cancels (throws Error)
};

// The fresh state: Gaussians initialised in the scene box with options.seed, identity
// appearances, empty Adam states.
TrainState InitialTrainState(const TrainingScene& scene, const TrainOptions& options);

// Runs iterations state->iteration + 1 .. options.iterations on `state` (in place).
TrainReport RunIterations(const TrainingScene& scene,
                          const TrainOptions& options,
                          const TrainControl& control,
                          TrainState* state);

// Trains from scratch or from control.resume_from and writes every output file into
// control.run_dir. On resume the options stored in the checkpoint are used, except
// `iterations`, `checkpoint_every` and `threads`, which come from `options`. Throws
// InputError for a checkpoint of another scene, NumericError for a non-finite loss.
TrainReport Train(const TrainingScene& scene,
                  const TrainOptions& options,
                  const TrainControl& control);

}  // namespace eogs::train
