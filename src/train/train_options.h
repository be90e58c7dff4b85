// Options of `eogs train` (METHOD §2–6). Defaults are the EOGS preset of the reference
// (`baseogs`: 5000 iterations, no opacity reset, no early stopping, no optical flow) with two
// measured deviations (README, "Where eogs differs from the reference"): translucency pruning
// (opacity < 0.1 after iteration 300) and shadows and view consistency from iteration 500
// instead of 1000. They live only here; schemas/train_config.schema.json repeats them and a test
// keeps the two equal.
// PresetOptions("eogspp") is the EOGS++ preset (METHOD §5.2 `eogsplus`).
// Iterations are 1-based as in the reference: a term "starting at s" is active when
// iteration > s.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace eogs::train {

inline constexpr const char* kTrainConfigSchemaVersion = "1.0";

struct TrainOptions {
  // ---- schedule ----
  int iterations = 5000;      // total iterations, >= 1; the last performs no optimiser step
  std::uint64_t seed = 1337;  // seed of every random draw (init, views, backgrounds, δ)
  int threads = 0;            // worker threads, 0 = all; results are bit-identical per count
  int checkpoint_every = 0;   // write run/checkpoint.bin every N iterations, 0 = never

  // ---- images (METHOD §1.8) ----
  std::string mode = "rgb";  // "rgb" (d = 3), "3pan" (PAN in 3 channels), "pan1" (d = 1)
  // 3-band input in PAN modes: a PAN-equivalent, "mean" or "wv3_mix" (training_targets.h), or
  // "bands": 3pan trains on the 3 bands as they are (as rgb would; pan1 refuses a 3-band input).
  // "mean" since it scored better on JAX_068 (EOGS preset, 3pan, seed 1337: TSDF / nadir 1.23 /
  // 1.27 m against wv3_mix's 1.42 / 1.46; the mix's negative blue weight amplifies noise).
  std::string pan_from_rgb = "mean";
  double stretch_low_percentile = 0.5;    // 11/16-bit inputs: DN at this percentile -> 0, [0, 50)
  double stretch_high_percentile = 99.5;  // ... and at this one -> 1, (50, 100]
  // Targets = target_gain × the scaled DN (our addition; 1 = the reference's /255), (0, 1]:
  // the DN mapped to 1 becomes dn_high / target_gain.
  double target_gain = 1.0;
  // Train on the images reduced k times per axis (k×k block means; our addition, 1 = the
  // reference's full resolution). The cameras keep their normalised coordinates, so the model
  // and every export stay at full resolution; only the training rasters shrink (about k² fewer
  // pixels per render). The optical flow then works on the reduced rasters; its gate, logs and
  // the shifts in cameras.json stay in full-resolution pixels.
  int image_downsample = 1;  // >= 1

  // ---- initialisation (METHOD §2.2) ----
  double target_density_per_m3 = 0.13;  // Gaussians per m³ drawn in [−1, 1]³ (N = ρ·8·s³), > 0
  double init_box_margin = 1.1;         // keep points inside (m·min_world, m·max_world), >= 1
  double init_colour = 1.1;             // initial colour (0.5 + C0·f_dc) of every channel
  double init_opacity = 0.01;           // initial opacity, (0, 1)
  int init_knn = 3;                     // neighbours of the isotropic RMS-distance scale, >= 1

  // ---- Gaussian optimiser (METHOD §2.3), Adam ----
  double lr_position = 1.6e-4;        // × spatial_lr_scale = 2·max|x − mean(x)|, world units
  double lr_features = 2.5e-3;        // SH DC coefficients
  double lr_opacity = 0.05;           // opacity logits
  double lr_scaling = 5e-3;           // log scales
  double lr_rotation = 1e-3;          // quaternions
  double adam_beta1 = 0.9;            // [0, 1)
  double adam_beta2 = 0.999;          // [0, 1)
  double adam_eps = 1e-15;            // > 0
  double prune_opacity_logit = -6.0;  // Gaussians with logit below are removed every iteration
  // Translucency pruning (our addition; the reference never does it: set 0 for its behaviour):
  // from iteration > prune_translucent_after (after an opacity reset: more than
  // prune_translucent_after_reset iterations after it), also remove every iteration the
  // Gaussians whose opacity is below
  // prune_translucent_below. Against the "fog" of translucent Gaussians (opacity ~0.01, the
  // initial value) that the per-view colour correction absorbs and that pulls the
  // non-normalised altitude render up: on JAX_068 (EOGS preset, rgb, 5000 iterations, with
  // shadows from 500, seed 1337) nadir MAE 1.27 m at 0.2, 1.31 at 0.3, 1.41 at 0.1, 1.75 at
  // 0.03, 5.41 without either change; seeds 2 and 3: 1.30 and 1.30 at 0.2, 1.33 and 1.31 at
  // 0.1. The eogspp preset keeps 0.1 (at 0.2 it scored worse with the resets).
  double prune_translucent_below = 0.2;     // opacity, [0, 1); 0 = off (the reference)
  int prune_translucent_after = 300;        // iterations, >= 0
  int prune_translucent_after_reset = 300;  // iterations after a reset, >= 0
  // Densification (train/densification.h; METHOD §5.3's clone/split path, disabled in the
  // reference): every densify_every iterations in (densify_from_iteration,
  // densify_until_iteration], clone or split the Gaussians whose mean screen-space gradient of
  // the main render reaches densify_grad_threshold (normalised image units); clone when the
  // largest scale is at most densify_percent_dense × the spatial learning-rate scale.
  // densify_until_iteration = 0: never (the reference).
  int densify_until_iteration = 0;       // >= 0
  int densify_from_iteration = 500;      // >= 0
  int densify_every = 100;               // >= 1
  double densify_grad_threshold = 2e-6;  // > 0
  double densify_percent_dense = 0.01;   // > 0

  // ---- camera optimiser (METHOD §2.3–2.4), Adam over colour correction and γ ----
  double lr_camera = 0.01;
  double camera_adam_eps = 1e-8;
  double in_shadow_init = 0.05;  // initial in-shadow factor γ, [0, 1]

  // ---- losses (METHOD §4) ----
  double lambda_dssim = 0.2;            // L_photo = (1 − λ)·L1 + λ·(1 − SSIM), [0, 1]
  int ssim_window = 11;                 // odd, pixels
  double ssim_sigma = 1.5;              // pixels, > 0
  double weight_photometric = 1.0;      // >= 0
  double weight_opacity = 0.1;          // opacity sparsity Σσ(o)/N_init, >= 0
  double weight_shadow_entropy = 0.01;  // binary-shadow entropy, >= 0 (active with the shadows)
  double weight_altitude_consistency = 0.01;  // l_ec, >= 0
  double weight_colour_consistency = 0.1;     // l_cc, >= 0

  // ---- shadow mapping (METHOD §3.5) ----
  int shadow_start_iteration = 500;  // active when iteration > this (reference: 1000)
  double shadow_slope_per_m = 0.4;   // l = exp(slope·min(Δ, 0)), > 0
  double sun_enlargement = 2.0;      // sun raster covers f × the footprint, >= 1
  double sun_render_scale = 1.0;     // sun raster pixels per view pixel (1 = reference), (0, 1]
  double out_of_frame_altitude_m = -100.0;  // sampled altitude outside a raster

  // ---- view consistency (METHOD §4.2) ----
  int consistency_start_iteration = 500;  // active when iteration > this (reference: 1000)
  double perturbation_extent = 0.01;      // δ = clip(N(0, 1), −1, 1) × extent, per metre
  double consistency_tolerance_m = 0.30;  // mask |a − a_s| < tolerance
  // Perturbed raster pixels per view pixel along each axis (1 = the reference), (0, 1]: the
  // perturbed render is sampled at normalised coordinates, so a coarser one is a blurred target.
  double consistency_render_scale = 1.0;

  // ---- opacity reset (METHOD §5.4) ----
  // At iterations that are multiples of this (never the last one), after the optimiser step
  // and pruning: α ← min(α, opacity_reset_value) and the opacity group's Adam moments are
  // zeroed. 0 = never (EOGS); 3000 in EOGS++.
  int opacity_reset_interval = 0;
  double opacity_reset_value = 0.01;  // (0, 1); the code's 0.01; the paper's 0.05 in EOGS++
  // One more reset, this many iterations after the shadows start (at shadow_start_iteration +
  // this, never the last iteration), so that the surface re-forms under the shadow model instead
  // of keeping what it grew to explain shadows without it. 0 = none (the reference).
  int opacity_reset_after_shadows = 0;

  // ---- early stopping (METHOD §5.5) ----
  // Every early_stop_check_every iterations, the mean photometric loss since the previous check
  // is compared with the best so far; training stops after early_stop_patience checks without
  // a strict improvement (the final, not the best, parameters are kept). 0 = off (EOGS); 600
  // checks (6000 iterations) in EOGS++.
  int early_stop_patience = 0;
  // >= 0. 0 (our addition; off by default): a check at the end of every epoch of the training
  // views, so that each check averages every view's loss once. The views' losses differ by up
  // to a half on JAX_068, and a 10-iteration window holds some views twice and others not at
  // all: with seed 1337 the window 2731–2740 (view 003, the easiest, twice; 018, the hardest,
  // absent) stayed the best of every EOGS++ run, which therefore all stopped at 8740.
  int early_stop_check_every = 10;
  // true (our addition; off by default): once the patience has run out, training goes on to the
  // end of the opacity-reset cycle, the iteration before the next reset, and stops there, where
  // the model has had the longest to recover from the last reset; a new best in the meantime
  // resets the counter as usual and the run goes on. The reference stops at the check itself,
  // wherever it falls in the cycle. No effect without opacity resets.
  bool early_stop_at_cycle_end = false;

  // ---- optical-flow pointing correction (METHOD §6, estimator of the deviation table) ----
  std::string flow_estimator = "none";     // "none" (EOGS), "dis" (EOGS++), "phase_correlate"
  std::string flow_dis_preset = "medium";  // "ultrafast", "fast", "medium"
  // DIS variational refinement iterations per scale, -1 = the preset's (flow::ShiftOptions).
  int flow_dis_refinement_iterations = -1;
  std::string flow_reduction = "median";  // "median" or "mean" of the DIS flow field
  double flow_max_shift_px = 5.0;         // applied when (|dx| + |dy|)/2 < this, > 0
  int flow_start_iteration = 1500;        // active when iteration > this
  // What fixes the frame of the model against the flow-corrected views. With every view warped
  // by its own estimate (the reference) the model and all shifts are free to move together, and
  // any bias of the estimator makes them drift: on JAX_068's raw RPCs all 8 views' shifts ramped
  // to 3–5 px over iterations 1500–2300. "free": the reference. "first_view": the first training
  // view gets no correction (as a bundle adjustment fixes one camera); measured on that run it
  // slowed the drift but scored worse (nadir 1.31 vs 1.19 m). "mean": each view is warped by its
  // estimate minus the mean of the training views' latest accepted estimates, so the views'
  // mean stays where the cameras put it. "scene": each view is warped by its estimate minus
  // J_v·t, with t the world translation whose image motions J_v·t (J_v the view's pixel
  // Jacobian) best fit the training views' latest accepted estimates in least squares: a
  // translation of the whole model changes no image, so the flow cannot see it, and "mean"
  // still lets the model drift in height. On `eogs synth` with ±1.5 px pointing errors (96 m,
  // 1500 iterations, flow from 500) "mean" recovered the errors only up to such a translation
  // (up to 0.8 px per view, a ~1 m vertical move of the model; RMS 0.11 px after it). On JAX_068's
  // raw RPCs with DIS fast, "scene" kept every estimate within ±0.3 px where "free" slid to −7 px,
  // and scored the same (TSDF 1.250 vs 1.254 m, nadir 1.33 vs 1.26): "free" stays the EOGS
  // default. The eogspp preset uses "scene": with its opacity resets the free frame let the
  // model rise 4 m on JAX_068's bundle-adjusted RPCs (one world translation explained all 8
  // views' 2–8.5 px shifts to 0.13 px RMS) and scored nadir/TSDF 1.86/1.99 m against 1.73/1.87.
  std::string flow_frame = "free";
  // Temporal smoothing of each view's estimate over its visits, (0, 1]: an accepted estimate e
  // moves the view's running estimate s by s ← s + flow_smoothing·(e − s) (the first accepted
  // one, or the first after a rejected one, sets s = e), and s replaces e in the frame fix and the
  // warp. 1 = the reference: every visit is warped by its own estimate. That is an undamped
  // feedback loop (the model follows each warp, and the next estimate corrects for it): on
  // JAX_068's 17 views (EOGS++ preset, bundle-adjusted RPCs, DIS medium) a view's successive
  // estimates alternated in sign and grew to ±1 px (0.7–0.8 px standard deviation per view over
  // iterations 2001–3000) and the photometric loss rose from 0.078 to 0.089 once the warp began;
  // at 0.2 they scatter by 0.025 px and the loss keeps falling.
  double flow_smoothing = 1.0;

  // ---- learn-wv (METHOD §6.8) ----
  // A learnable offset (b_u, b_v) per training view, added to its affine camera; trained with
  // Adam (lr_camera, camera_adam_eps) when iteration > learn_wv_start_iteration. The sun and
  // perturbed cameras are built from the shifted camera (the reference uses the unshifted one).
  bool learn_wv = false;
  int learn_wv_start_iteration = 1500;

  // Throws ConfigError "config: 'train.<field>' must be ..., got <value> [<source>]".
  void Check(const std::string& source = "") const;

  // Feature channels d of the mode (3 for rgb and 3pan, 1 for pan1).
  int FeatureDim() const { return mode == "pan1" ? 1 : 3; }
};

// Names of the presets, for --preset: "eogs" (TrainOptions{}) and "eogspp".
std::vector<std::string> PresetNames();

// The options of a preset: "eogs" = TrainOptions{}; "eogspp" = EOGS++ (METHOD §5.2 `eogsplus`):
// 40 000 iterations at most, mode 3pan, opacity reset every 3000 iterations, early stopping
// with patience 600 checks, DIS flow pointing correction in the scene frame, translucency
// pruning at 0.1. Throws ConfigError for another name.
TrainOptions PresetOptions(const std::string& name);

// Options from a config JSON {"schema_version": "1.0", "train": {...}} applied over `base`.
// Strict: an unknown key or a wrong type throws ConfigError naming the key and the file; the
// result is checked with Check(path).
TrainOptions ReadTrainConfig(const std::string& path, const TrainOptions& base = {});

// Applies one "train.<field>=<value>" override (the --set syntax) over `options`. Throws
// ConfigError naming the key for an unknown field or a value of the wrong type. Does not Check.
void ApplyTrainOverride(const std::string& assignment, TrainOptions* options);

// The options as the JSON object of the "train" section (every field, for run reports).
std::string TrainOptionsJson(const TrainOptions& options);

// Names of every field, in declaration order (for error messages and the schema test).
std::vector<std::string> TrainOptionNames();

}  // namespace eogs::train
