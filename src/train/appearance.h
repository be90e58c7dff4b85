// Per-view appearance of METHOD §3.5–3.6: the shadow factor l from shadow mapping through the
// sun camera, and the learnable colour correction and in-shadow factor γ,
//   cc = M·raw + β,   shaded = l·cc + (1 − l)·γ·cc,
// each with its backward pass. Images are planar [C, H, W]; altitudes are metres.
#pragma once

#include "util/image.h"

#include <vector>

namespace eogs::train {

// Learnable appearance of one view (METHOD §2.4) for d feature channels (d = 3, or 1 in pan1
// mode where M is 1×1). Initial value: M = I, β = 0, γ = in_shadow_init.
struct ViewAppearance {
  int dim = 3;
  std::vector<double> colour_matrix;  // [d, d] row-major: cc_c = Σ_k M[c, k]·raw_k + β_c
  std::vector<double> colour_bias;    // [d]
  std::vector<double> in_shadow;      // [d] γ, multiplies cc where the pixel is in shadow

  static ViewAppearance Identity(int dim, double in_shadow_init = 0.05);
};

// dL/d(parameters) of a ViewAppearance, same layout.
struct AppearanceGrads {
  std::vector<double> dL_dcolour_matrix;  // [d, d]
  std::vector<double> dL_dcolour_bias;    // [d]
  std::vector<double> dL_din_shadow;      // [d]

  static AppearanceGrads ZerosLike(const ViewAppearance& appearance);
};

// Geometry of the shadow lookup (METHOD §3.5). A pixel p of the view with normalised centre
// (u, v) and rendered altitude a(p) lies on the sun ray that the enlarged sun camera images at
//   u' = (u − q_u·a(p)) / f,   v' = (v − q_v·a(p)) / f,
// with q = A·d_sun (M_sun = [[1, 0, −q_u], [0, 1, −q_v], [0, 0, 1]]) and f the enlargement.
// The sun render may cover only a window of the enlarged sun raster (the part the lookup reads,
// ShadowLookupWindow): columns [x0, x0 + width) and rows [y0, y0 + height) of a full_width ×
// full_height raster; width × height is then the render's size. full_width = 0: the render is
// the full raster.
struct SunRasterWindow {
  int x0 = 0;
  int y0 = 0;
  int width = 0;
  int height = 0;
  int full_width = 0;
  int full_height = 0;
};

struct ShadowMapping {
  double q_u = 0;                         // −M_sun[0, 2], normalised units per metre
  double q_v = 0;                         // −M_sun[1, 2]
  double enlargement = 2;                 // f
  double slope_per_m = 0.4;               // l = exp(slope·min(Δ, 0)), Δ = a − a_sun, 1/m
  double out_of_frame_altitude_m = -100;  // a_sun where |u'| > 1 or |v'| > 1 (pixel lit)
  SunRasterWindow window;                 // what the sun render covers (per render)
};

// The window of the full_width × full_height sun raster holding every bilinear tap that the
// shadow lookup of `altitude` reads (in-frame samples only), `margin` pixels more on each side,
// clipped to the raster; at least 1 × 1. Rendering only it gives the same shadow factor and
// gradients as the full raster (METHOD §3.5; the f = 2 enlargement of the reference renders about
// 4× the view's pixels, of which the lookup reads about a third).
template <typename T>
SunRasterWindow ShadowLookupWindow(const util::Image<T>& altitude,
                                   const ShadowMapping& mapping,
                                   int full_width,
                                   int full_height,
                                   int margin = 2);

// Shadow factor l [1, H, W] of a view from its altitude render [1, H, W] and the enlarged sun
// camera's altitude render [1, Hs, Ws] (any size; 2H × 2W in the reference; or a window of it,
// mapping.window), sampled bilinearly with zero padding at (u', v').
template <typename T>
void ShadowFactor(const util::Image<T>& altitude,
                  const util::Image<T>& sun_altitude,
                  const ShadowMapping& mapping,
                  util::Image<T>* shadow);

// Backward of ShadowFactor: adds dL/da (directly through Δ and through the sampling coordinates
// u', v') to dL_daltitude and dL/da_sun to dL_dsun_altitude (both must be pre-sized).
template <typename T>
void ShadowFactorBackward(const util::Image<T>& altitude,
                          const util::Image<T>& sun_altitude,
                          const ShadowMapping& mapping,
                          const util::Image<T>& dL_dshadow,
                          util::Image<T>* dL_daltitude,
                          util::Image<T>* dL_dsun_altitude);

// shaded = cc·(l + (1 − l)·γ) with cc = M·raw + β; `shadow` null means l = 1 (before the
// shadow start iteration: shaded = cc). raw and shaded are [d, H, W].
template <typename T>
void ApplyAppearance(const ViewAppearance& appearance,
                     const util::Image<T>& raw,
                     const util::Image<T>* shadow,
                     util::Image<T>* shaded);

// Backward of ApplyAppearance: adds to dL_draw [d, H, W], dL_dshadow [1, H, W] (when both
// `shadow` and it are non-null) and `grads`. When `shadow` is null, γ gets no gradient.
template <typename T>
void ApplyAppearanceBackward(const ViewAppearance& appearance,
                             const util::Image<T>& raw,
                             const util::Image<T>* shadow,
                             const util::Image<T>& dL_dshaded,
                             util::Image<T>* dL_draw,
                             util::Image<T>* dL_dshadow,
                             AppearanceGrads* grads);

// Mean of the appearances of several views (test views use the average of the training views'
// colour corrections and in-shadow factors, METHOD §2.4). Throws InternalError when empty or
// dimensions differ.
ViewAppearance AverageAppearance(const std::vector<ViewAppearance>& appearances);

}  // namespace eogs::train
