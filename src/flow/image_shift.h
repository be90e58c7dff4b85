// One global image-space shift between an observation and a render (METHOD §6, with the
// estimator of the deviation table: OpenCV DIS optical flow reduced to one vector, or phase
// correlation), and the warp that applies it.
//
// Convention (METHOD §6.4): the shift Δ̄ = (dx_px, dy_px) satisfies
//     observation(p) ≈ render(p + Δ̄)
// for pixel positions p in the pixel-centre convention of camera/pixel_convention.h (integer
// values are pixel centres; +x = columns to the right, +y = rows down). So a render whose
// content sits 2.5 px right of and 1.5 px above the observation's gives Δ̄ = (+2.5, −1.5), and
// ApplyImageShift(render, Δ̄) is aligned with the observation. Raising an RPC's SAMP_OFF by
// 2.5 px and lowering its LINE_OFF by 1.5 px moves every projection of that camera by
// (+2.5, −1.5) px, so the model's render through it is shifted by that much relative to the
// (unchanged) image: Δ̄ = (+2.5, −1.5). In normalised affine units the render's camera offset
// would change by b_u −= 2·dx/W, b_v −= 2·dy/H to remove the shift (METHOD §6.6).
#pragma once

#include "util/image.h"

#include <cstdint>
#include <optional>
#include <string>

namespace eogs::flow {

enum class ShiftEstimator {
  kDis,             // cv::DISOpticalFlow dense flow, reduced to one vector (the default)
  kPhaseCorrelate,  // cv::phaseCorrelate with a Hanning window (cheaper, one peak)
  kEcc,             // cv::findTransformECC translation, coarse to fine (gain/offset invariant)
};

enum class DisPreset { kUltrafast, kFast, kMedium };  // cv::DISOpticalFlow::PRESET_*

enum class ShiftReduction {
  kMedian,  // per-axis (weighted) median of the flow field (the default)
  kMean,    // per-axis (weighted) mean, as the reference does with RAFT
};

struct ShiftOptions {
  ShiftEstimator estimator = ShiftEstimator::kDis;
  DisPreset dis_preset = DisPreset::kMedium;
  // DIS only: iterations of the variational refinement at each scale; -1 = the preset's (5 for
  // fast and medium, 0 for ultrafast). The refinement smooths the dense field; its median hardly
  // moves without it (JAX_068 real pair, medium: within 0.01 px) and medium costs 25–30 % less
  // on 2 threads (eogs_flow_bench), ~45 % on one.
  int dis_refinement_iterations = -1;
  ShiftReduction reduction = ShiftReduction::kMedian;
  // Accept the shift when (|dx| + |dy|)/2 < max_shift_px (METHOD §6.4: 5 px).
  double max_shift_px = 5.0;
  // DIS only: pixels within this many pixels of the image border are left out of the
  // reduction (the flow there is extrapolated). >= 0.
  int border_px = 8;
};

struct ImageShift {
  double dx_px = 0;         // columns: observation(p) ≈ render(p + (dx, dy))
  double dy_px = 0;         // rows
  bool accepted = false;    // finite and (|dx| + |dy|)/2 < max_shift_px
  double magnitude_px = 0;  // (|dx| + |dy|)/2
  double spread_px = 0;     // DIS: median |flow − Δ̄| (L1 over the axes); phase correlation: 0
  double response = 0;      // phase correlation: peak response in [0, 1]; ECC: the final
                            // correlation coefficient in [-1, 1]; DIS: 1
  // Pixels that entered the reduction. DIS: every 2^s-th pixel per axis inside the border, s
  // the preset's finest pyramid level (1 for medium, 2 for fast and ultrafast), where DIS
  // estimates the field before upsampling it; ECC: every pixel inside the border of positive
  // weight.
  std::int64_t num_pixels = 0;
};

// Estimates the global shift. `observation` and `render` are [C, H, W] with the same shape
// (C = 1 or 3; three channels are averaged to one), values nominally in [0, 1]; both are
// stretched to 8 bits with one common linear map (their joint 0.5–99.5 % range, taken
// from every second pixel per axis) for DIS.
// `weights`, when given, is [1, H, W] >= 0 (0 = masked out, e.g. the render's opacity or a
// validity mask); DIS then reduces with weighted statistics, ECC leaves the zero-weight
// pixels out; phase correlation ignores it.
// Throws InternalError for mismatched shapes (a programming error); a result with
// accepted = false when nothing is usable (e.g. a constant image).
ImageShift EstimateImageShift(const util::Image<float>& observation,
                              const util::Image<float>& render,
                              const ShiftOptions& options,
                              const util::Image<float>* weights = nullptr);

// out(p) = image(p + (dx_px, dy_px)) per channel, bilinear, border padding (coordinates are
// clamped to the raster, as grid_sample's padding_mode="border"). [C, H, W] -> [C, H, W].
util::Image<float> ApplyImageShift(const util::Image<float>& image, double dx_px, double dy_px);

// Adjoint of ApplyImageShift with respect to the image (the shift is a constant: no gradient
// flows into it, METHOD §6.5): adds dL/dimage into *dL_dimage (shaped like dL_dout).
void ApplyImageShiftBackward(const util::Image<float>& dL_dout,
                             double dx_px,
                             double dy_px,
                             util::Image<float>* dL_dimage);

// Names used in configs: "dis" / "phase_correlate" / "ecc", "ultrafast" / "fast" / "medium",
// "median" / "mean". std::nullopt for any other name.
std::optional<ShiftEstimator> ShiftEstimatorFromName(const std::string& name);
std::optional<DisPreset> DisPresetFromName(const std::string& name);
std::optional<ShiftReduction> ShiftReductionFromName(const std::string& name);

}  // namespace eogs::flow
