// Differentiable tile rasterizer of 3D Gaussians seen by an affine satellite camera
// (METHOD §3.1–3.4). Per Gaussian: (u, v, a) = A·μ + b; 2D mean in pixels
// p = ((u+1)·W − 1)/2 (camera/pixel_convention.h); screen covariance Σ₂ = J·Σ·Jᵀ + 0.3 px²·I with
// the constant Jacobian J = diag(W/2, H/2)·A[0:2, :]; altitude a = A₃·μ + b₃ in metres. Gaussians
// are composited front to back in order of decreasing altitude (ties: lower index first), with
//   α = min(0.99, o·exp(−½ dᵀ Σ₂⁻¹ d)),  d = pixel centre − p,
// a pair contributing only if α ≥ 1/255 and dᵀ Σ₂⁻¹ d ≤ 9 (the 3σ ellipse, the reference's
// 3σ extent), and a pixel stopping before the Gaussian that would take its transmittance T
// below 1e-4. Outputs per pixel: C_c = Σ f_c·α·T + T·bg_c for the d feature channels
// (colour = 0.5 + C0·f_dc, gaussian_model.h), altitude Σ a·α·T + T·bg_alt (not normalised), and
// accumulated opacity 1 − T. The result depends only on the inputs, never on the thread count
// or tile size (up to float round-off between kernels).
#pragma once

#include "camera/affine_camera.h"
#include "splat/gaussian_model.h"
#include "util/image.h"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace eogs::splat {

// Compositing constants of METHOD §3.2.
inline constexpr double kDilationPx2 = 0.3;        // added to both diagonal entries of Σ₂
inline constexpr double kMinAlpha = 1.0 / 255.0;   // pairs below are skipped
inline constexpr double kMaxAlpha = 0.99;          // α is clamped to this
inline constexpr double kMinTransmittance = 1e-4;  // a pixel stops before T would drop below
inline constexpr double kMaxMahalanobisSq = 9.0;   // 3σ support
inline constexpr int kMaxFeatureDim = 6;           // d ≤ 6

// Inner-loop implementation. All give the same image up to float round-off.
enum class RasterKernel {
  kVectorized,  // the widest available of kAvx512 and kAvx2, else kScalar
  kAvx512,      // 8×8 tiles, two tile rows (16 pixels) per instruction
  kAvx2,        // 8×8 tiles, one tile row (8 pixels) per instruction
  kScalar,      // straightforward per-pixel loop over the tile list with std::exp (the
                // portable path and the benchmark's scalar baseline); tile_size 8 or 16
};

// Whether this build and CPU can run `kernel` (kVectorized and kScalar always can).
bool RasterKernelAvailable(RasterKernel kernel);

struct RenderSettings {
  std::vector<float> background;       // [d] feature value of transparent pixels (after activation)
  float background_altitude_m = 0.0f;  // altitude of transparent pixels, metres
  RasterKernel kernel = RasterKernel::kVectorized;
  int tile_size = 8;  // pixels per tile side, 8 or 16 (kVectorized: 8)
  // true: bin each Gaussian by the bounding box of its support ellipse, shrunk to where
  // o·G ≥ 1/255 (exact culling of zero-contribution pairs). false: bin by the reference's
  // square of half-side ceil(3·sqrt(λmax)) (more pairs, same image).
  bool tight_bounds = true;
  // true: composite the altitude (and opacity) only; RenderOutput::features stays empty and the
  // backward takes no feature gradient. Same altitude and opacity as a full render, at a fraction
  // of the cost (the sun render of the shadow model needs nothing else).
  bool altitude_only = false;

  // Throws ConfigError naming the field when a setting is out of range for `feature_dim`.
  void Check(int feature_dim) const;
};

struct RenderOutput {
  util::ImageF features;               // [d, H, W] (empty with altitude_only)
  util::ImageF altitude_m;             // [1, H, W] metres
  util::ImageF opacity;                // [1, H, W] accumulated opacity 1 − T_final
  std::int64_t num_contributions = 0;  // Gaussian-pixel pairs composited
  std::int64_t num_tile_pairs = 0;     // Gaussian-tile pairs after binning
};

// dL/d(output); an empty image means a zero gradient for that output.
struct RenderOutputGrads {
  util::ImageF dL_dfeatures;    // [d, H, W] or empty
  util::ImageF dL_daltitude_m;  // [1, H, W] or empty
  util::ImageF dL_dopacity;     // [1, H, W] or empty
};

// Gradient to the camera's constant offset (b_u, b_v), in normalised image units
// (sum over Gaussians of dL/d(u, v) of their 2D means; METHOD §6.8).
struct CameraGrads {
  Eigen::Vector2d dL_db_uv = Eigen::Vector2d::Zero();
};

// Per-Gaussian statistics of the screen-space mean gradient, for 3DGS-style densification
// (train/densification.h): a backward given this adds, for every Gaussian that received a
// gradient in that render, |dL/d(u, v)| of its 2D mean (normalised image units, the 3DGS NDC
// "viewspace" gradient) to norm_sum[g] and 1 to count[g]. Both are sized like the model.
struct ScreenGradientStats {
  std::vector<double> norm_sum;
  std::vector<std::int32_t> count;
};

// What the forward keeps for the backward: projected Gaussians, per-tile sorted lists, and per
// pixel the final transmittance and the length of its composited prefix. Reuse one object
// across calls to avoid reallocation; it is valid for the model, camera and settings of the
// last RasterizeForward only.
class RenderState {
 public:
  RenderState();
  ~RenderState();
  RenderState(RenderState&&) noexcept;
  RenderState& operator=(RenderState&&) noexcept;

  struct Impl;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Renders `model` through `camera` (raster camera.width × camera.height). Stores what the
// backward needs in *state (required). Throws ConfigError for invalid settings and
// InternalError for inconsistent model shapes. Gaussians with a non-finite mean or altitude are
// not rendered.
RenderOutput RasterizeForward(const GaussianModel& model,
                              const camera::AffineCamera& camera,
                              const RenderSettings& settings,
                              RenderState* state);

// The same, writing into *output and reusing its image buffers when their shapes match (saves
// the allocation and page faults of a fresh 800×800×5 output per call).
void RasterizeForward(const GaussianModel& model,
                      const camera::AffineCamera& camera,
                      const RenderSettings& settings,
                      RenderState* state,
                      RenderOutput* output);

// Backward of the RasterizeForward call that filled `state` (same model, camera, settings).
// Adds dL/d(parameters) into *grads (shaped like the model, e.g. GaussianGrads::ZerosLike)
// and dL/d(b_u, b_v) into *camera_grads (may be null), and accumulates *screen_stats (may be
// null; sized like the model). Deterministic: the result does not depend on the number of
// threads.
void RasterizeBackward(const GaussianModel& model,
                       const camera::AffineCamera& camera,
                       const RenderSettings& settings,
                       const RenderState& state,
                       const RenderOutputGrads& output_grads,
                       GaussianGrads* grads,
                       CameraGrads* camera_grads,
                       ScreenGradientStats* screen_stats = nullptr);

}  // namespace eogs::splat
