// The products of `eogs train` in a run folder and how the next stages load them:
//   model.ply          standard 3DGS PLY, binary little endian, one vertex per Gaussian with
//                      float x y z nx ny nz f_dc_0..2 opacity scale_0..2 rot_0..3. Positions are
//                      UTM metres minus the offset (E0, N0, 0) stated in the header comments
//                      ("comment utm_offset_m E0 N0 0", "comment epsg N"); scale_k = log σ_k in
//                      metres; opacity is the logit; rot is the quaternion (w, x, y, z) as
//                      trained; f_dc are the SH DC coefficients (colour = 0.5 + C0·f_dc). In
//                      pan1 mode (d = 1) f_dc_0..2 all hold the single feature
//                      ("comment feature_dim 1").
//   cameras.json       per training view: colour_matrix [d·d], colour_bias [d], in_shadow [d];
//                      with the flow correction the view's last estimate "flow_shift_px"
//                      [dx, dy] (observation(p) ≈ render(p + Δ̄), flow/image_shift.h),
//                      "flow_shift_accepted", "flow_shift_iteration"; with learn-wv
//                      "camera_offset_uv" [b_u, b_v] (normalised, added to the camera's b);
//                      plus "test_average", the mean used for any other view (METHOD §2.4)
//   train_report.json  options, scene, scaling, timings, losses (trainer.h)
#pragma once

#include "camera/affine_camera.h"
#include "io/scene_manifest.h"
#include "splat/gaussian_model.h"
#include "train/appearance.h"
#include "train/train_options.h"
#include "train/trainer.h"
#include "train/training_scene.h"
#include "util/image.h"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace eogs::train {

// Writes model.ply, cameras.json and train_report.json into run_dir (atomically).
void WriteTrainedRun(const TrainingScene& scene,
                     const TrainOptions& options,
                     const TrainState& state,
                     const TrainReport& report,
                     const std::string& scene_manifest_path,
                     const std::string& run_dir);

// 3DGS PLY of a model in the world frame, written as UTM − (E0, N0, 0) metres.
void WriteGaussianPly(const splat::GaussianModel& model,
                      double scale_m,
                      const Eigen::Vector3d& center_utm,
                      int epsg,
                      const std::string& path);

// Reads a PLY written by WriteGaussianPly back into the world frame. Throws InputError naming
// the file for a missing, truncated or foreign file.
splat::GaussianModel ReadGaussianPly(const std::string& path, double scale_m);

struct TrainedRun {
  std::string run_dir;
  std::string scene_manifest_path;            // as recorded by training ("" when trained in memory)
  std::optional<io::SceneManifest> manifest;  // read when the path is set
  TrainOptions options;                       // effective options of the run
  double scale_m = 1;
  double min_altitude_m = 0;                // background altitude used in training
  splat::GaussianModel model;               // world frame
  std::vector<std::string> view_names;      // training views, in training order
  std::vector<ViewAppearance> appearances;  // learned, one per training view
  ViewAppearance test_appearance;           // mean of the training appearances
  std::vector<ViewFlowShift> flow_shifts;   // per training view; iteration 0 = none estimated
  std::vector<std::array<double, 2>> camera_offsets_uv;  // per training view; learn-wv, else 0

  // The view's own appearance for a training view, test_appearance otherwise.
  const ViewAppearance& AppearanceFor(const std::string& view_name) const;
};

// Loads model.ply, cameras.json and train_report.json of a run folder (and the scene manifest
// the report names, when it exists). Throws InputError naming the file and field.
TrainedRun LoadTrainedRun(const std::string& run_dir);

// Render of one camera with a run's appearance (METHOD §3.3 export background: colour
// (1, 0, 1) or 1 for d = 1, altitude min_altitude_m, opacity 0).
struct AppearanceRender {
  util::ImageF raw;         // [d, H, W] before colour correction
  util::ImageF shaded;      // [d, H, W] colour correction and, with a sun, the shadow factor
  util::ImageF shadow;      // [1, H, W] shadow factor l (all 1 without a sun direction)
  util::ImageF altitude_m;  // [1, H, W] metres
  util::ImageF opacity;     // [1, H, W]
};

// Renders `camera`; when `sun_direction_world` is set (d with (A·d)_3 = 1) the sun camera is
// rendered too (options.sun_enlargement, sun_render_scale) and shadows are applied.
AppearanceRender RenderWithAppearance(const TrainedRun& run,
                                      const camera::AffineCamera& camera,
                                      const std::optional<Eigen::Vector3d>& sun_direction_world,
                                      const ViewAppearance& appearance);

}  // namespace eogs::train
