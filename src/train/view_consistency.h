// View-consistency losses on a perturbed camera (METHOD §4.2). The perturbed camera of a view
// is A' = M·A, b' = b with M = [[1, 0, δ_u], [0, 1, δ_v], [0, 0, 1]]: a shear of the image plane
// proportional to the altitude in metres. Each pixel p of the view (normalised centre (u, v),
// altitude a(p)) is reprojected to (u + δ_u·a(p), v + δ_v·a(p)) and the perturbed render is
// sampled there (bilinear, zero padding; altitude −100 out of frame). With the detached mask
//   m = (|a(p) − a_s| < tolerance) ∧ (|u'| < 1) ∧ (|v'| < 1)
// the losses are l_ec = Σ m·|a − a_s| / Σ m (metres) and l_cc = Σ_p Σ_c m·|raw_c − rgb_s,c| / Σ m
// (summed over channels); both are 0 for an empty mask.
#pragma once

#include "camera/affine_camera.h"
#include "util/image.h"

#include <cstdint>

namespace eogs::train {

// The perturbed camera A' = M·A, b' = b of METHOD §4.2.
camera::AffineCamera PerturbedCamera(const camera::AffineCamera& view,
                                     double delta_u,
                                     double delta_v);

struct ViewConsistencyOptions {
  double delta_u = 0;  // perturbation of u per metre of altitude
  double delta_v = 0;
  double altitude_tolerance_m = 0.30;     // occlusion/validity tolerance of the mask
  double out_of_frame_altitude_m = -100;  // sampled altitude outside the perturbed frame
  double weight_altitude = 0.01;          // weight of l_ec in the gradients
  double weight_colour = 0.1;             // weight of l_cc in the gradients
};

struct ViewConsistencyValue {
  double altitude_m = 0;       // l_ec
  double colour = 0;           // l_cc
  std::int64_t num_valid = 0;  // Σ m
};

// Gradient buffers (each may be null; when given it is pre-sized like its input and ADDED to).
template <typename T>
struct ViewConsistencyGrads {
  util::Image<T>* dL_draw = nullptr;                 // [d, H, W]
  util::Image<T>* dL_daltitude = nullptr;            // [1, H, W], direct and via coordinates
  util::Image<T>* dL_dperturbed_raw = nullptr;       // [d, H, W]
  util::Image<T>* dL_dperturbed_altitude = nullptr;  // [1, H, W]
};

// Losses and gradients of weight_altitude·l_ec + weight_colour·l_cc. The perturbed render
// covers the view's normalised square; its raster may be coarser than the view's (it is
// sampled at normalised coordinates).
template <typename T>
ViewConsistencyValue ViewConsistencyLoss(const util::Image<T>& raw,
                                         const util::Image<T>& altitude,
                                         const util::Image<T>& perturbed_raw,
                                         const util::Image<T>& perturbed_altitude,
                                         const ViewConsistencyOptions& options,
                                         const ViewConsistencyGrads<T>& grads = {});

}  // namespace eogs::train
