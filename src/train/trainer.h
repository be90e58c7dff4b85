// The EOGS training loop (METHOD §5.1): one training view per iteration in random epochs;
// main render, sun render and shadow mapping (iteration > shadow_start_iteration), colour
// correction and in-shadow factor, photometric loss, view consistency on a perturbed camera
// (iteration > consistency_start_iteration), opacity sparsity and shadow entropy; backward
// through every render; Adam on the Gaussians and on the view's appearance (not on the last
// iteration); pruning of Gaussians with opacity logit < prune_opacity_logit with their Adam
// state. Deterministic for a seed and a thread count.
// EOGS++ additions, each behind an option (train_options.h): opacity reset (METHOD §5.4) after
// the step and pruning; early stopping on the photometric loss (§5.5); the optical-flow
// pointing correction of the trained view (§6: the shift Δ̄ between the observation and the
// final render, estimated by flow/image_shift.h, warps the render in the photometric loss
// only, with no gradient through Δ̄); learn-wv offsets (b_u, b_v) per view (§6.8) trained with
// the rasterizer's camera-offset gradient of the main, perturbed and sun renders, all three
// cameras built from the shifted camera. Densification (train/densification.h, off by default)
// clones and splits Gaussians by their main-render screen gradient after the step and pruning.
//
// Files written into the run folder (all atomically, except the append-only log):
//   train_log.jsonl     one JSON object per iteration: iteration, view, loss terms, Gaussian
//                       count, time per phase in ms; with the flow, "flow_shift_px" [dx, dy]
//                       and "flow_accepted" (flow_frame mean or scene, or flow_smoothing
//                       < 1: also this visit's estimate, "flow_estimate_px"; flow_smoothing
//                       < 1: also the view's running estimate, "flow_smoothed_px"); with learn-wv,
//                       "camera_offset_uv" [b_u, b_v]
//   checkpoint.bin      every checkpoint_every iterations (train/checkpoint.h)
//   model.ply           the final model, standard 3DGS PLY (train/trained_run.h)
//   cameras.json        the learned per-view appearance, and (trained_run.h) the last flow
//                       shift and the learn-wv offset of each view
//   train_report.json   options, scene, scaling, iterations, wall/phase times, peak memory,
//                       final losses, and "stop": whether, when and why training stopped
#pragma once

#include "splat/gaussian_model.h"
#include "splat/rasterizer.h"
#include "train/adam.h"
#include "train/appearance.h"
#include "train/early_stopping.h"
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

// The parameter array of one group (means, SH features, opacity logits, log scales, quaternions).
std::vector<float>& GroupParams(splat::GaussianModel& m, GaussianGroup g);

// The last flow shift of a view (METHOD §6): observation(p) ≈ render(p + Δ̄), Δ̄ = (dx, dy) the
// shift applied (the estimate itself unless TrainOptions::flow_frame fixes a frame or
// TrainOptions::flow_smoothing averages the visits).
struct ViewFlowShift {
  double dx_px = 0;
  double dy_px = 0;
  bool accepted = false;  // within the gate, so the warp was applied
  int iteration = 0;      // iteration of the estimate, 0 = never estimated
  // The view's estimate before any frame fix: the estimator's shift of that iteration, or with
  // flow_smoothing < 1 the running estimate over the view's accepted visits.
  double estimate_dx_px = 0, estimate_dy_px = 0;
};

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
  EarlyStoppingState early_stopping;
  std::vector<ViewFlowShift> flow_shifts;             // per view
  std::vector<std::array<double, 2>> camera_offsets;  // per view: learn-wv (b_u, b_v), normalised
  std::vector<AdamState<double>> camera_offset_adam;  // per view
  // Densification: main-render screen gradients since the last densification (sized like
  // the model while densification is on, empty otherwise).
  splat::ScreenGradientStats screen_gradients;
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

// Wall time per phase, milliseconds (summed over iterations in a report). The flow estimate runs
// concurrently with the perturbed camera's forward, loss and backward, so the phases can sum to
// more than `iteration`, the whole iteration's wall time.
struct PhaseTimes {
  double main_forward = 0;
  double main_backward = 0;
  double sun_forward = 0;
  double sun_backward = 0;
  double perturbed_forward = 0;
  double perturbed_backward = 0;
  double losses = 0;     // appearance, shadow lookup, photometric, consistency, regularisers
  double flow = 0;       // flow-shift estimation and the warp with its backward
  double optimizer = 0;  // Adam steps, pruning and the opacity reset
  double iteration = 0;  // the whole iteration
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
  std::uint64_t num_cloned = 0;  // densification, this run
  std::uint64_t num_split = 0;
  LossTerms final_losses;
  // Mean photometric loss over the first and the last 10% of this run's iterations.
  double photometric_first = 0;
  double photometric_last = 0;
  // How training ended: early stopping (METHOD §5.5) or train.iterations reached.
  bool early_stopped = false;
  int best_check_iteration = 0;  // early stopping: iteration of the best check mean (0 = off)
  double best_check_photometric = 0;
  std::string stop_reason;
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

// Runs iterations state->iteration + 1 .. options.iterations on `state` (in place), or up to
// the iteration at which early stopping fires (that iteration performs no optimiser step and
// no opacity reset, like the last one).
TrainReport RunIterations(const TrainingScene& scene,
                          const TrainOptions& options,
                          const TrainControl& control,
                          TrainState* state);

// The options a run resumed from `resume_dir` (a run folder holding checkpoint.bin) trains
// with: those stored in the checkpoint, except `iterations`, `checkpoint_every` and `threads`,
// which come from `requested`. Load the TrainingScene with these (its targets, sun cameras and
// shadow lookups depend on the mode, the stretch, the downsampling and the sun settings).
// Throws InputError naming the file for a missing, truncated or foreign checkpoint.
TrainOptions ResumedTrainOptions(const std::string& resume_dir, const TrainOptions& requested);

// The option names (config-JSON keys) whose values differ between `a` and `b`, ignoring
// `iterations`, `checkpoint_every` and `threads` (the three a resume may change).
std::vector<std::string> ResumeConflicts(const TrainOptions& a, const TrainOptions& b);

// Trains from scratch or from control.resume_from and writes every output file into
// control.run_dir. On resume `options` must be ResumedTrainOptions(control.resume_from, ...)
// (ConfigError naming the first differing option otherwise: the scene was then loaded for
// another training). Throws InputError for a checkpoint of another scene, NumericError for a
// non-finite loss.
TrainReport Train(const TrainingScene& scene,
                  const TrainOptions& options,
                  const TrainControl& control);

}  // namespace eogs::train
