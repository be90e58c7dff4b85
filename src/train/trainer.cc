#include "train/trainer.h"

#include "camera/affine_camera.h"
#include "flow/image_shift.h"
#include "splat/rasterizer.h"
#include "train/checkpoint.h"
#include "train/densification.h"
#include "train/initialization.h"
#include "train/losses.h"
#include "train/trained_run.h"
#include "train/view_consistency.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parallel.h"

#include <Eigen/QR>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <sys/resource.h>

namespace eogs::train {
namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::json;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::int64_t PeakRssBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::int64_t>(usage.ru_maxrss) * 1024;  // Linux reports KiB
}

int Stride(GaussianGroup group, int feature_dim) {
  switch (group) {
    case kMeans:
    case kScaling:
      return 3;
    case kFeatures:
      return feature_dim;
    case kOpacity:
      return 1;
    case kRotation:
      return 4;
    default:
      return 0;
  }
}

const std::vector<float>& GroupGrads(const splat::GaussianGrads& g, GaussianGroup group) {
  switch (group) {
    case kMeans:
      return g.dL_dmeans;
    case kFeatures:
      return g.dL_dfeatures;
    case kOpacity:
      return g.dL_dopacity_logits;
    case kScaling:
      return g.dL_dlog_scales;
    default:
      return g.dL_dquats;
  }
}

double GroupLr(const TrainOptions& o, GaussianGroup g, double spatial_lr_scale) {
  switch (g) {
    case kMeans:
      return o.lr_position * spatial_lr_scale;
    case kFeatures:
      return o.lr_features;
    case kOpacity:
      return o.lr_opacity;
    case kScaling:
      return o.lr_scaling;
    default:
      return o.lr_rotation;
  }
}

int PopView(TrainState* state, int num_views) {
  if (state->view_stack.empty())
    for (int v = 0; v < num_views; ++v) state->view_stack.push_back(v);
  const auto k = static_cast<std::ptrdiff_t>(state->rng.UniformIndex(state->view_stack.size()));
  const int view = state->view_stack[static_cast<std::size_t>(k)];
  state->view_stack.erase(state->view_stack.begin() + k);
  return view;
}

// Whether the opacities are reset after the optimiser step of iteration `it` (not the last).
bool IsOpacityResetIteration(const TrainOptions& o, int it) {
  if (o.opacity_reset_interval > 0 && it % o.opacity_reset_interval == 0) return true;
  return o.opacity_reset_after_shadows > 0 &&
         it == o.shadow_start_iteration + o.opacity_reset_after_shadows;
}

// The last opacity reset strictly before iteration `it`, 0 = none.
int LastOpacityResetBefore(const TrainOptions& o, int it) {
  int last = o.opacity_reset_interval > 0
                 ? (it - 1) / o.opacity_reset_interval * o.opacity_reset_interval
                 : 0;
  const int after_shadows = o.shadow_start_iteration + o.opacity_reset_after_shadows;
  if (o.opacity_reset_after_shadows > 0 && after_shadows < it) last = std::max(last, after_shadows);
  return last;
}

// The pruning threshold (an opacity logit) after iteration `it`: prune_opacity_logit, raised to
// the logit of prune_translucent_below once translucency pruning is active, i.e. more than
// prune_translucent_after iterations after the start, or more than
// prune_translucent_after_reset after the last opacity reset before `it` (the reset of
// iteration `it` itself comes after this pruning).
double PruneLogit(const TrainOptions& o, int it) {
  if (o.prune_translucent_below <= 0) return o.prune_opacity_logit;
  const int last_reset = LastOpacityResetBefore(o, it);
  const int delay = last_reset > 0 ? o.prune_translucent_after_reset : o.prune_translucent_after;
  if (it - last_reset <= delay) return o.prune_opacity_logit;
  return std::max(o.prune_opacity_logit, splat::Logit(o.prune_translucent_below));
}

// Removes Gaussians whose opacity logit is below the threshold, with their Adam state.
void Prune(double threshold, TrainState* state) {
  splat::GaussianModel& m = state->model;
  std::vector<std::uint8_t> keep(m.size());
  bool any = false;
  for (std::size_t i = 0; i < m.size(); ++i) {
    keep[i] = !(m.opacity_logits[i] < threshold);
    any |= !keep[i];
  }
  if (!any) return;
  for (int g = 0; g < kNumGroups; ++g) {
    const auto group = static_cast<GaussianGroup>(g);
    const int stride = Stride(group, m.feature_dim);
    CompactRows(keep, stride, &GroupParams(m, group));
    state->gaussian_adam[g].Compact(keep, stride);
  }
  if (!state->screen_gradients.count.empty())
    CompactScreenGradientStats(keep, &state->screen_gradients);
}

// Whether iteration `it` collects the main render's screen gradients, and whether it ends
// with a densification (after the step and pruning, before an opacity reset).
bool CollectsScreenGradients(const TrainOptions& o, int it) {
  return it <= o.densify_until_iteration;
}
bool IsDensifyIteration(const TrainOptions& o, int it) {
  return it <= o.densify_until_iteration && it > o.densify_from_iteration &&
         it % o.densify_every == 0;
}

void CheckFinite(const LossTerms& terms, int iteration, const TrainOptions& options) {
  if (std::isfinite(terms.total)) return;
  std::ostringstream msg;
  msg << "train: loss is not finite at iteration " << iteration
      << "; lower 'train.lr_position' (now " << options.lr_position << ")";
  throw NumericError(msg.str());
}

Json LossJson(const LossTerms& t) {
  return Json{{"total", t.total},
              {"photometric", t.photometric},
              {"l1", t.l1},
              {"ssim", t.ssim},
              {"opacity", t.opacity},
              {"shadow_entropy", t.shadow_entropy},
              {"altitude_consistency_m", t.altitude_consistency_m},
              {"colour_consistency", t.colour_consistency},
              {"consistency_pixels", t.consistency_pixels}};
}

// α ← min(α, value) for every Gaussian and zeroed Adam moments of the opacity group
// (METHOD §5.4).
void ResetOpacity(double value, TrainState* state) {
  const auto logit = static_cast<float>(splat::Logit(value));
  for (float& o : state->model.opacity_logits) o = std::min(o, logit);
  state->gaussian_adam[kOpacity].ZeroMoments();
}

flow::ShiftOptions FlowOptions(const TrainOptions& o) {
  flow::ShiftOptions f;
  f.estimator = *flow::ShiftEstimatorFromName(o.flow_estimator);
  f.dis_preset = *flow::DisPresetFromName(o.flow_dis_preset);
  f.dis_refinement_iterations = o.flow_dis_refinement_iterations;
  f.reduction = *flow::ShiftReductionFromName(o.flow_reduction);
  // The estimates are in training pixels, the gate in full-resolution pixels.
  f.max_shift_px = o.flow_max_shift_px / o.image_downsample;
  return f;
}

// Mean of the views' latest flow estimates that were accepted (zero when none is): the common
// shift that flow_frame "mean" takes out (pixels).
Eigen::Vector2d MeanAcceptedFlowEstimate(const std::vector<ViewFlowShift>& shifts) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const ViewFlowShift& f : shifts) {
    if (f.iteration == 0 || !f.accepted) continue;
    sum += Eigen::Vector2d(f.estimate_dx_px, f.estimate_dy_px);
    ++n;
  }
  return n > 0 ? Eigen::Vector2d(sum / n) : sum;
}

// Pixel Jacobian of a view's affine camera: d(col, row)/d(world x) (rows of A scaled from the
// normalised [-1, 1] raster to pixels).
Eigen::Matrix<double, 2, 3> PixelJacobian(const camera::AffineCamera& camera) {
  Eigen::Matrix<double, 2, 3> j;
  j.row(0) = camera.A.row(0) * (0.5 * camera.width);
  j.row(1) = camera.A.row(1) * (0.5 * camera.height);
  return j;
}

// The world translation t (scene frame units) whose image motions J_v·t best explain the views'
// latest accepted flow estimates in least squares (minimum norm when under-determined, zero when
// none is accepted): the part of the estimates that moving the whole model would produce, which
// flow_frame "scene" takes out.
Eigen::Vector3d SceneTranslationOfFlowEstimates(const std::vector<ViewFlowShift>& shifts,
                                                const std::vector<TrainingView>& views) {
  std::vector<int> accepted;
  for (std::size_t v = 0; v < shifts.size(); ++v) {
    if (shifts[v].iteration != 0 && shifts[v].accepted) accepted.push_back(static_cast<int>(v));
  }
  if (accepted.empty()) return Eigen::Vector3d::Zero();
  Eigen::MatrixXd j(2 * accepted.size(), 3);
  Eigen::VectorXd e(2 * accepted.size());
  for (std::size_t k = 0; k < accepted.size(); ++k) {
    const int v = accepted[k];
    j.middleRows<2>(2 * k) = PixelJacobian(views[v].camera);
    e.segment<2>(2 * k) = Eigen::Vector2d(shifts[v].estimate_dx_px, shifts[v].estimate_dy_px);
  }
  return j.completeOrthogonalDecomposition().solve(e);
}

std::string StopReason(const TrainOptions& o, const TrainReport& r, int num_views) {
  std::ostringstream out;
  if (r.early_stopped) {
    const int window = o.early_stop_check_every > 0 ? o.early_stop_check_every : num_views;
    out << "early stopping: the mean photometric loss of ";
    if (o.early_stop_check_every > 0)
      out << window << " iterations";
    else
      out << "an epoch (" << window << " views)";
    out << " did not improve on its best (" << r.best_check_photometric << " at iteration "
        << r.best_check_iteration << ") for " << o.early_stop_patience << " checks ("
        << o.early_stop_patience * window << " iterations)";
    if (o.early_stop_at_cycle_end && o.opacity_reset_interval > 0)
      out << ", then trained to the end of its opacity-reset cycle (iteration " << r.iterations
          << ")";
  } else {
    out << "reached train.iterations (" << o.iterations << ")";
  }
  return out.str();
}

// Keeps the log lines of iterations <= last_iteration (a resumed run continues the log).
void TruncateLog(const std::string& path, int last_iteration) {
  std::ifstream in(path);
  if (!in) return;
  std::string kept, line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const Json j = Json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("iteration")) break;
    if (j["iteration"].get<int>() > last_iteration) break;
    kept += line + "\n";
  }
  in.close();
  util::WriteFileAtomically(path, kept);
}

}  // namespace

std::vector<float>& GroupParams(splat::GaussianModel& m, GaussianGroup g) {
  switch (g) {
    case kMeans:
      return m.means;
    case kFeatures:
      return m.features;
    case kOpacity:
      return m.opacity_logits;
    case kScaling:
      return m.log_scales;
    default:
      return m.quats;
  }
}

std::map<std::string, double> PhaseTimes::AsMap() const {
  return {{"main_forward", main_forward},
          {"main_backward", main_backward},
          {"sun_forward", sun_forward},
          {"sun_backward", sun_backward},
          {"perturbed_forward", perturbed_forward},
          {"perturbed_backward", perturbed_backward},
          {"losses", losses},
          {"flow", flow},
          {"optimizer", optimizer},
          {"iteration", iteration}};
}

TrainState InitialTrainState(const TrainingScene& scene, const TrainOptions& options) {
  TrainState state;
  state.rng = Rng(options.seed);
  InitializationOptions init;
  init.density_per_m3 = options.target_density_per_m3;
  init.box_margin = options.init_box_margin;
  init.colour = options.init_colour;
  init.opacity = options.init_opacity;
  init.knn = options.init_knn;
  init.feature_dim = options.FeatureDim();
  InitializationResult r =
      InitializeGaussians(scene.min_world, scene.max_world, scene.scale_m, init, &state.rng);
  state.model = std::move(r.model);
  state.spatial_lr_scale = r.spatial_lr_scale;
  state.num_initial = state.model.size();
  for (int g = 0; g < kNumGroups; ++g)
    state.gaussian_adam[g] =
        AdamState<float>(GroupParams(state.model, static_cast<GaussianGroup>(g)).size());
  const int d = options.FeatureDim();
  for (std::size_t v = 0; v < scene.views.size(); ++v) {
    state.appearances.push_back(ViewAppearance::Identity(d, options.in_shadow_init));
    state.colour_adam.emplace_back(static_cast<std::size_t>(d * d + d));
    state.in_shadow_adam.emplace_back(static_cast<std::size_t>(d));
    state.flow_shifts.emplace_back();
    state.camera_offsets.push_back({0.0, 0.0});
    state.camera_offset_adam.emplace_back(2);
  }
  return state;
}

TrainReport RunIterations(const TrainingScene& scene,
                          const TrainOptions& options,
                          const TrainControl& control,
                          TrainState* state) {
  const auto run_start = Clock::now();
  const int d = options.FeatureDim();
  const int num_views = static_cast<int>(scene.views.size());
  EOGS_CHECK(num_views > 0);
  EOGS_CHECK_EQ(state->appearances.size(), scene.views.size());
  TrainReport report;
  report.start_iteration = state->iteration;
  report.num_initial = state->num_initial;
  SsimOptions ssim;
  ssim.window = options.ssim_window;
  ssim.sigma = options.ssim_sigma;
  AdamHyper camera_hyper{
      options.lr_camera, options.adam_beta1, options.adam_beta2, options.camera_adam_eps};

  const std::string log_path =
      (std::filesystem::path(control.run_dir) / "train_log.jsonl").string();
  if (state->iteration > 0) TruncateLog(log_path, state->iteration);
  std::ofstream log(log_path, state->iteration > 0 ? std::ios::app : std::ios::trunc);
  if (!log) throw IoError("train: cannot write '" + log_path + "'");

  splat::RenderState main_state, sun_state, perturbed_state;
  const bool flow_on = options.flow_estimator != "none";
  const flow::ShiftOptions flow_options = flow_on ? FlowOptions(options) : flow::ShiftOptions{};
  const bool early_stopping_on = options.early_stop_patience > 0;
  EarlyStopping early_stopping(std::max(1, options.early_stop_patience), state->early_stopping);
  const AdamHyper offset_hyper = camera_hyper;
  const int total = options.iterations - state->iteration;
  const int tail = std::max(1, total / 10);
  double first_sum = 0;
  int first_count = 0;
  std::deque<double> recent_photometric;  // the last `tail` iterations (early stop included)
  // Each view's SSIM target moments, filtered on the view's first iteration.
  std::vector<std::optional<SsimTargetMoments<float>>> target_moments(scene.views.size());

  for (int it = state->iteration + 1; it <= options.iterations; ++it) {
    const auto iteration_start = Clock::now();
    PhaseTimes t;
    LossTerms terms;
    const int v = PopView(state, num_views);
    const TrainingView& view = scene.views[v];
    const ViewAppearance& appearance = state->appearances[v];
    // learn-wv: the view's camera with its offset, and the sun camera built from it
    // (sun b = diag(1/f, 1/f, 1)·b, so the sun offset moves by offset/f).
    camera::AffineCamera view_camera = view.camera;
    camera::AffineCamera sun_camera = view.sun_camera;
    const bool learn_wv = options.learn_wv && it > options.learn_wv_start_iteration;
    if (options.learn_wv) {
      const std::array<double, 2>& offset = state->camera_offsets[v];
      for (int k = 0; k < 2; ++k) {
        view_camera.b[k] += offset[k];
        sun_camera.b[k] += offset[k] / view.shadow.enlargement;
      }
    }
    splat::RenderSettings settings;
    settings.background.resize(d);
    for (int c = 0; c < d; ++c) settings.background[c] = static_cast<float>(state->rng.Uniform());
    settings.background_altitude_m = static_cast<float>(scene.min_altitude_m);
    // The shadow map reads only the sun render's altitude (METHOD §3.5).
    splat::RenderSettings sun_settings = settings;
    sun_settings.altitude_only = true;
    const bool shadows = it > options.shadow_start_iteration;
    const bool consistency = it > options.consistency_start_iteration;
    double delta_u = 0, delta_v = 0;
    if (consistency) {
      delta_u = std::clamp(state->rng.Normal(), -1.0, 1.0) * options.perturbation_extent;
      delta_v = std::clamp(state->rng.Normal(), -1.0, 1.0) * options.perturbation_extent;
    }
    const splat::GaussianModel& model = state->model;

    // ---- forward ----
    auto t0 = Clock::now();
    const splat::RenderOutput main =
        splat::RasterizeForward(model, view_camera, settings, &main_state);
    t.main_forward = MsSince(t0);
    // The sun render covers only the window of the enlarged raster that the shadow lookup of
    // this view's altitude reads (same shadow factor and gradients as the full raster).
    splat::RenderOutput sun;
    ShadowMapping shadow_mapping = view.shadow;
    camera::AffineCamera sun_render_camera = sun_camera;
    if (shadows) {
      t0 = Clock::now();
      const SunRasterWindow window =
          ShadowLookupWindow(main.altitude_m, shadow_mapping, sun_camera.width, sun_camera.height);
      if (window.full_width > 0) {
        shadow_mapping.window = window;
        sun_render_camera =
            camera::CropRaster(sun_camera, window.x0, window.y0, window.width, window.height);
      }
      sun = splat::RasterizeForward(model, sun_render_camera, sun_settings, &sun_state);
      t.sun_forward = MsSince(t0);
    }
    camera::AffineCamera perturbed_camera = PerturbedCamera(view_camera, delta_u, delta_v);
    perturbed_camera.width = std::max(
        1, static_cast<int>(std::lround(options.consistency_render_scale * view_camera.width)));
    perturbed_camera.height = std::max(
        1, static_cast<int>(std::lround(options.consistency_render_scale * view_camera.height)));

    // ---- losses and their gradients w.r.t. the renders ----
    t0 = Clock::now();
    const int h = view_camera.height, w = view_camera.width;
    splat::RenderOutputGrads main_grads, sun_grads, perturbed_grads;
    main_grads.dL_dfeatures = util::ImageF(d, h, w);
    main_grads.dL_daltitude_m = util::ImageF(1, h, w);
    util::ImageF shadow, dL_dshadow;
    if (shadows) {
      ShadowFactor(main.altitude_m, sun.altitude_m, shadow_mapping, &shadow);
      dL_dshadow = util::ImageF(1, h, w);
    }
    util::ImageF shaded;
    ApplyAppearance(appearance, main.features, shadows ? &shadow : nullptr, &shaded);
    util::ImageF dL_dshaded(shaded.channels(), h, w);
    double losses_ms = MsSince(t0);

    // The flow estimate reads only the observation and `shaded`, and the view-consistency
    // branch (perturbed render, its loss and its backward) does not depend on the shift, so the
    // two run concurrently: DIS is only partly parallel and the branch fills the other core.
    // Each branch's result is independent of the scheduling. The phases below are timed in
    // their branches, so their sum exceeds the iteration's wall time ("iteration").
    const bool flow_this_view = flow_on && it > options.flow_start_iteration &&
                                !(options.flow_frame == "first_view" && v == 0);
    flow::ImageShift estimate;
    double consistency_ms = 0, warp_ms = 0;
    splat::CameraGrads main_camera_grads, sun_camera_grads, perturbed_camera_grads;
    splat::GaussianGrads grads = splat::GaussianGrads::ZerosLike(model);
    const auto estimate_flow = [&] {
      if (!flow_this_view) return;
      const auto tf = Clock::now();
      estimate = flow::EstimateImageShift(view.target, shaded, flow_options);
      t.flow += MsSince(tf);
    };
    const auto view_consistency = [&] {
      if (!consistency) return;
      auto tc = Clock::now();
      const splat::RenderOutput perturbed =
          splat::RasterizeForward(model, perturbed_camera, settings, &perturbed_state);
      t.perturbed_forward = MsSince(tc);
      tc = Clock::now();
      perturbed_grads.dL_dfeatures =
          util::ImageF(d, perturbed_camera.height, perturbed_camera.width);
      perturbed_grads.dL_daltitude_m =
          util::ImageF(1, perturbed_camera.height, perturbed_camera.width);
      ViewConsistencyOptions vc;
      vc.delta_u = delta_u;
      vc.delta_v = delta_v;
      vc.altitude_tolerance_m = options.consistency_tolerance_m;
      vc.out_of_frame_altitude_m = options.out_of_frame_altitude_m;
      vc.weight_altitude = options.weight_altitude_consistency;
      vc.weight_colour = options.weight_colour_consistency;
      const ViewConsistencyValue c =
          ViewConsistencyLoss(main.features,
                              main.altitude_m,
                              perturbed.features,
                              perturbed.altitude_m,
                              vc,
                              ViewConsistencyGrads<float>{&main_grads.dL_dfeatures,
                                                          &main_grads.dL_daltitude_m,
                                                          &perturbed_grads.dL_dfeatures,
                                                          &perturbed_grads.dL_daltitude_m});
      terms.altitude_consistency_m = c.altitude_m;
      terms.colour_consistency = c.colour;
      terms.consistency_pixels = c.num_valid;
      consistency_ms = MsSince(tc);
      tc = Clock::now();
      splat::RasterizeBackward(model,
                               perturbed_camera,
                               settings,
                               perturbed_state,
                               perturbed_grads,
                               &grads,
                               learn_wv ? &perturbed_camera_grads : nullptr);
      t.perturbed_backward = MsSince(tc);
    };
    util::ParallelInvoke(estimate_flow, view_consistency);
    losses_ms += consistency_ms;

    t0 = Clock::now();
    // Optical-flow pointing correction (METHOD §6.4–6.5): the photometric loss sees
    // final(p + Δ̄); Δ̄ is a constant (no gradient), the image gets the warp's adjoint.
    bool warped = false;
    flow::ImageShift shift;
    flow::ImageShift smoothed_estimate;  // the view's running estimate, before the frame fix
    util::ImageF shifted;
    if (flow_this_view) {
      const auto tf = Clock::now();
      shift = estimate;
      ViewFlowShift& stored = state->flow_shifts[v];
      const bool smooth = estimate.accepted && stored.iteration != 0 && stored.accepted;
      if (smooth) {  // flow_smoothing: the view's running estimate replaces this visit's
        shift.dx_px = stored.estimate_dx_px +
                      options.flow_smoothing * (estimate.dx_px - stored.estimate_dx_px);
        shift.dy_px = stored.estimate_dy_px +
                      options.flow_smoothing * (estimate.dy_px - stored.estimate_dy_px);
      }
      stored.estimate_dx_px = shift.dx_px;
      stored.estimate_dy_px = shift.dy_px;
      stored.accepted = estimate.accepted;
      stored.iteration = it;
      smoothed_estimate = shift;
      if (options.flow_frame == "mean" && estimate.accepted) {
        const Eigen::Vector2d mean = MeanAcceptedFlowEstimate(state->flow_shifts);
        shift.dx_px -= mean.x();
        shift.dy_px -= mean.y();
      }
      if (options.flow_frame == "scene" && estimate.accepted) {
        const Eigen::Vector2d common =
            PixelJacobian(view.camera) *
            SceneTranslationOfFlowEstimates(state->flow_shifts, scene.views);
        shift.dx_px -= common.x();
        shift.dy_px -= common.y();
      }
      stored.dx_px = shift.dx_px;
      stored.dy_px = shift.dy_px;
      if (shift.accepted) {
        shifted = flow::ApplyImageShift(shaded, shift.dx_px, shift.dy_px);
        warped = true;
      }
      warp_ms += MsSince(tf);
    }
    util::ImageF dL_dshifted;
    if (warped) dL_dshifted = util::ImageF(shaded.channels(), h, w);
    if (!target_moments[v]) target_moments[v] = ComputeSsimTargetMoments(view.target, ssim);
    const PhotometricLossValue photo = PhotometricLoss(warped ? shifted : shaded,
                                                       view.target,
                                                       options.lambda_dssim,
                                                       ssim,
                                                       options.weight_photometric,
                                                       warped ? &dL_dshifted : &dL_dshaded,
                                                       &*target_moments[v]);
    if (warped) {
      const auto tf = Clock::now();
      flow::ApplyImageShiftBackward(dL_dshifted, shift.dx_px, shift.dy_px, &dL_dshaded);
      warp_ms += MsSince(tf);
    }
    terms.photometric = photo.total;
    terms.l1 = photo.l1;
    terms.ssim = photo.ssim;
    if (shadows)
      terms.shadow_entropy = ShadowEntropyLoss(shadow, options.weight_shadow_entropy, &dL_dshadow);
    AppearanceGrads appearance_grads = AppearanceGrads::ZerosLike(appearance);
    ApplyAppearanceBackward(appearance,
                            main.features,
                            shadows ? &shadow : nullptr,
                            dL_dshaded,
                            &main_grads.dL_dfeatures,
                            shadows ? &dL_dshadow : nullptr,
                            &appearance_grads);
    if (shadows) {
      sun_grads.dL_daltitude_m = util::ImageF(1, sun_render_camera.height, sun_render_camera.width);
      ShadowFactorBackward(main.altitude_m,
                           sun.altitude_m,
                           shadow_mapping,
                           dL_dshadow,
                           &main_grads.dL_daltitude_m,
                           &sun_grads.dL_daltitude_m);
    }
    terms.opacity = OpacitySparsityLoss(model.opacity_logits,
                                        state->num_initial,
                                        options.weight_opacity,
                                        &grads.dL_dopacity_logits);
    terms.total = options.weight_photometric * terms.photometric +
                  options.weight_opacity * terms.opacity +
                  options.weight_shadow_entropy * terms.shadow_entropy +
                  options.weight_altitude_consistency * terms.altitude_consistency_m +
                  options.weight_colour_consistency * terms.colour_consistency;
    t.losses = losses_ms + MsSince(t0) - warp_ms;
    t.flow += warp_ms;
    CheckFinite(terms, it, options);
    bool stop = false;
    if (early_stopping_on) {
      early_stopping.Add(terms.photometric);
      // check_every 0: at the end of an epoch, when the last view of the stack was drawn.
      const bool check = options.early_stop_check_every > 0
                             ? it % options.early_stop_check_every == 0
                             : state->view_stack.empty();
      if (check) early_stopping.Check(it);
      state->early_stopping = early_stopping.state();
      // At the check that exhausts the patience, or (early_stop_at_cycle_end) at the last
      // iteration before the next opacity reset while the patience stays exhausted.
      stop = early_stopping.exhausted() &&
             (!options.early_stop_at_cycle_end || options.opacity_reset_interval <= 0 ||
              IsOpacityResetIteration(options, it + 1));
    }
    const bool last = stop || it == options.iterations;

    // ---- backward through the renders ----
    t0 = Clock::now();
    // Densification's statistics start empty and then follow every pruning and densification
    // (RasterizeBackward checks their size).
    const bool collect = CollectsScreenGradients(options, it);
    if (collect && state->screen_gradients.count.empty())
      state->screen_gradients = ZeroScreenGradientStats(model.size());
    // learn-wv: dL/d(offset) = main + perturbed (b is shared) + sun / f (sun b = b / f; the
    // window's b is b·(full size / window size) + const, camera::CropRaster).
    splat::RasterizeBackward(model,
                             view_camera,
                             settings,
                             main_state,
                             main_grads,
                             &grads,
                             learn_wv ? &main_camera_grads : nullptr,
                             collect ? &state->screen_gradients : nullptr);
    t.main_backward = MsSince(t0);
    if (shadows) {
      t0 = Clock::now();
      splat::RasterizeBackward(model,
                               sun_render_camera,
                               sun_settings,
                               sun_state,
                               sun_grads,
                               &grads,
                               learn_wv ? &sun_camera_grads : nullptr);
      t.sun_backward = MsSince(t0);
    }

    // ---- optimiser (no step on the last iteration) and pruning ----
    t0 = Clock::now();
    if (!last) {
      for (int g = 0; g < kNumGroups; ++g) {
        const auto group = static_cast<GaussianGroup>(g);
        const AdamHyper hyper{GroupLr(options, group, state->spatial_lr_scale),
                              options.adam_beta1,
                              options.adam_beta2,
                              options.adam_eps};
        state->gaussian_adam[g].Step(
            hyper, GroupGrads(grads, group), &GroupParams(state->model, group));
      }
      ViewAppearance& app = state->appearances[v];
      std::vector<double> colour = app.colour_matrix;
      colour.insert(colour.end(), app.colour_bias.begin(), app.colour_bias.end());
      std::vector<double> colour_grad = appearance_grads.dL_dcolour_matrix;
      colour_grad.insert(colour_grad.end(),
                         appearance_grads.dL_dcolour_bias.begin(),
                         appearance_grads.dL_dcolour_bias.end());
      state->colour_adam[v].Step(camera_hyper, colour_grad, &colour);
      std::copy(colour.begin(), colour.begin() + d * d, app.colour_matrix.begin());
      std::copy(colour.begin() + d * d, colour.end(), app.colour_bias.begin());
      // γ has a gradient only when the shadow path exists (torch skips parameters without one).
      if (shadows)
        state->in_shadow_adam[v].Step(camera_hyper, appearance_grads.dL_din_shadow, &app.in_shadow);
      if (learn_wv) {
        const Eigen::Vector2d sun_window_scale(
            static_cast<double>(sun_camera.width) / sun_render_camera.width,
            static_cast<double>(sun_camera.height) / sun_render_camera.height);
        const Eigen::Vector2d g =
            main_camera_grads.dL_db_uv + perturbed_camera_grads.dL_db_uv +
            sun_camera_grads.dL_db_uv.cwiseProduct(sun_window_scale) / view.shadow.enlargement;
        std::vector<double> offset(state->camera_offsets[v].begin(),
                                   state->camera_offsets[v].end());
        state->camera_offset_adam[v].Step(offset_hyper, {g[0], g[1]}, &offset);
        state->camera_offsets[v] = {offset[0], offset[1]};
      }
    }
    Prune(PruneLogit(options, it), state);
    if (!last && IsDensifyIteration(options, it)) {
      const DensifyCounts added = Densify(
          {options.densify_grad_threshold, options.densify_percent_dense * state->spatial_lr_scale},
          &state->screen_gradients,
          state);
      report.num_cloned += added.cloned;
      report.num_split += added.split;
    }
    if (!CollectsScreenGradients(options, it + 1)) state->screen_gradients = {};
    if (!last && IsOpacityResetIteration(options, it))
      ResetOpacity(options.opacity_reset_value, state);
    t.optimizer = MsSince(t0);
    t.iteration = MsSince(iteration_start);
    state->iteration = it;

    // ---- bookkeeping ----
    report.phase_ms.main_forward += t.main_forward;
    report.phase_ms.main_backward += t.main_backward;
    report.phase_ms.sun_forward += t.sun_forward;
    report.phase_ms.sun_backward += t.sun_backward;
    report.phase_ms.perturbed_forward += t.perturbed_forward;
    report.phase_ms.perturbed_backward += t.perturbed_backward;
    report.phase_ms.losses += t.losses;
    report.phase_ms.flow += t.flow;
    report.phase_ms.optimizer += t.optimizer;
    report.phase_ms.iteration += t.iteration;
    const int done = it - report.start_iteration;
    if (done <= tail) {
      first_sum += terms.photometric;
      ++first_count;
    }
    recent_photometric.push_back(terms.photometric);
    if (static_cast<int>(recent_photometric.size()) > tail) recent_photometric.pop_front();
    report.final_losses = terms;
    Json line{{"iteration", it},
              {"view", view.name},
              {"loss", LossJson(terms)},
              {"num_gaussians", state->model.size()},
              {"time_ms", t.AsMap()}};
    if (flow_this_view) {  // full-resolution pixels
      const double k = options.image_downsample;
      line["flow_shift_px"] = {k * shift.dx_px, k * shift.dy_px};
      if (options.flow_frame == "mean" || options.flow_frame == "scene" ||
          options.flow_smoothing < 1)
        line["flow_estimate_px"] = {k * estimate.dx_px, k * estimate.dy_px};
      if (options.flow_smoothing < 1)
        line["flow_smoothed_px"] = {k * smoothed_estimate.dx_px, k * smoothed_estimate.dy_px};
      line["flow_accepted"] = shift.accepted;
    }
    if (options.learn_wv) line["camera_offset_uv"] = state->camera_offsets[v];
    log << line.dump() << "\n";
    if (options.checkpoint_every > 0 && it % options.checkpoint_every == 0 && !last) {
      log.flush();
      SaveCheckpoint(*state,
                     options,
                     scene,
                     (std::filesystem::path(control.run_dir) / "checkpoint.bin").string());
    }
    if (control.progress &&
        !control.progress(static_cast<double>(it) / options.iterations, "train"))
      throw Error("train: cancelled at iteration " + std::to_string(it));
    if (stop) {
      report.early_stopped = true;
      break;
    }
  }
  log.flush();
  report.iterations = state->iteration;
  report.num_final = state->model.size();
  report.photometric_first = first_count ? first_sum / first_count : 0;
  double last_sum = 0;
  for (double p : recent_photometric) last_sum += p;
  report.photometric_last =
      recent_photometric.empty() ? 0 : last_sum / static_cast<double>(recent_photometric.size());
  report.wall_time_s = MsSince(run_start) / 1000.0;
  report.peak_rss_bytes = PeakRssBytes();
  if (early_stopping_on) {
    report.best_check_iteration = state->early_stopping.best_iteration;
    report.best_check_photometric = state->early_stopping.best;
  }
  report.stop_reason = StopReason(options, report, static_cast<int>(scene.views.size()));
  return report;
}

namespace {

// `stored` with the three options a resume may change taken from `requested`.
TrainOptions WithResumeOverrides(TrainOptions stored, const TrainOptions& requested) {
  stored.iterations = requested.iterations;
  stored.checkpoint_every = requested.checkpoint_every;
  stored.threads = requested.threads;
  return stored;
}

}  // namespace

TrainOptions ResumedTrainOptions(const std::string& resume_dir, const TrainOptions& requested) {
  return WithResumeOverrides(
      ReadCheckpointOptions((std::filesystem::path(resume_dir) / "checkpoint.bin").string()),
      requested);
}

std::vector<std::string> ResumeConflicts(const TrainOptions& a, const TrainOptions& b) {
  const Json ja = Json::parse(TrainOptionsJson(a)), jb = Json::parse(TrainOptionsJson(b));
  std::vector<std::string> keys;
  for (const auto& [key, value] : ja.items()) {
    if (key == "iterations" || key == "checkpoint_every" || key == "threads") continue;
    if (!jb.contains(key) || jb[key] != value) keys.push_back(key);
  }
  return keys;
}

TrainReport Train(const TrainingScene& scene,
                  const TrainOptions& options,
                  const TrainControl& control) {
  options.Check();
  std::filesystem::create_directories(control.run_dir);
  util::ThreadLimit limit(options.threads);
  TrainState state;
  TrainOptions effective = options;
  if (!control.resume_from.empty()) {
    const std::string path =
        (std::filesystem::path(control.resume_from) / "checkpoint.bin").string();
    const TrainOptions stored = LoadCheckpoint(path, scene, &state);
    const std::vector<std::string> conflicts = ResumeConflicts(stored, options);
    if (!conflicts.empty()) {
      const Json a = Json::parse(TrainOptionsJson(options)),
                 b = Json::parse(TrainOptionsJson(stored));
      const std::string& key = conflicts.front();
      throw ConfigError("train: a resumed run keeps the options it was trained with; 'train." +
                        key + "' is " + a[key].dump() + " here but " + b[key].dump() +
                        " in the checkpoint (" + std::to_string(conflicts.size()) +
                        " option(s) differ) [" + path + "]");
    }
    effective = WithResumeOverrides(stored, options);
    effective.Check();
    if (state.iteration >= effective.iterations)
      throw ConfigError("train: the checkpoint is at iteration " + std::to_string(state.iteration) +
                        "; 'train.iterations' must exceed it "
                        "(train.iterations=" +
                        std::to_string(effective.iterations) + ") [" + path + "]");
    if (std::filesystem::absolute(control.resume_from) !=
        std::filesystem::absolute(control.run_dir)) {
      const std::string src =
          (std::filesystem::path(control.resume_from) / "train_log.jsonl").string();
      if (std::filesystem::exists(src))
        std::filesystem::copy_file(src,
                                   std::filesystem::path(control.run_dir) / "train_log.jsonl",
                                   std::filesystem::copy_options::overwrite_existing);
    }
  } else {
    state = InitialTrainState(scene, effective);
  }
  const TrainReport report = RunIterations(scene, effective, control, &state);
  WriteTrainedRun(scene, effective, state, report, control.scene_manifest, control.run_dir);
  return report;
}

}  // namespace eogs::train
