#include "train/appearance.h"

#include "train/banded_scatter.h"
#include "train/bilinear.h"
#include "train/reduce.h"
#include "util/check.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace eogs::train {
namespace {

constexpr std::size_t kRowGrain = 8;

// Sun-raster coordinates of pixel (x, y) at altitude a.
template <typename T>
inline void SunCoordinates(
    const ShadowMapping& m, int x, int y, int width, int height, T a, T* u_sun, T* v_sun) {
  const double u = PixelCentreNormalized(x, width);
  const double v = PixelCentreNormalized(y, height);
  *u_sun = static_cast<T>((u - m.q_u * a) / m.enlargement);
  *v_sun = static_cast<T>((v - m.q_v * a) / m.enlargement);
}

template <typename T>
inline bool InFrame(T u, T v) {
  return std::abs(u) <= T(1) && std::abs(v) <= T(1);
}

// Full-raster normalised sun coordinates -> the render's (a window of the raster, or all of it):
// u_render = u·su + ou with su = W/w, ou = (W − 2·x0)/w − 1 (camera::CropRaster).
template <typename T>
struct SunRenderCoordinates {
  bool identity = true;
  T su = 1, sv = 1, ou = 0, ov = 0;
  SunRenderCoordinates(const SunRasterWindow& window, int ws, int hs) {
    if (window.full_width == 0) return;
    EOGS_CHECK(window.width == ws && window.height == hs && window.x0 >= 0 && window.y0 >= 0 &&
               window.x0 + ws <= window.full_width && window.y0 + hs <= window.full_height)
        << "sun window " << window.x0 << "," << window.y0 << " " << ws << "x" << hs << " of "
        << window.full_width << "x" << window.full_height;
    identity = false;
    su = static_cast<T>(double(window.full_width) / ws);
    sv = static_cast<T>(double(window.full_height) / hs);
    ou = static_cast<T>(double(window.full_width - 2 * window.x0) / ws - 1);
    ov = static_cast<T>(double(window.full_height - 2 * window.y0) / hs - 1);
  }
  T U(T u) const { return identity ? u : u * su + ou; }
  T V(T v) const { return identity ? v : v * sv + ov; }
};

}  // namespace

ViewAppearance ViewAppearance::Identity(int dim, double in_shadow_init) {
  EOGS_CHECK(dim >= 1 && dim <= 3) << dim;
  ViewAppearance a;
  a.dim = dim;
  a.colour_matrix.assign(static_cast<std::size_t>(dim) * dim, 0.0);
  for (int c = 0; c < dim; ++c) a.colour_matrix[c * dim + c] = 1.0;
  a.colour_bias.assign(dim, 0.0);
  a.in_shadow.assign(dim, in_shadow_init);
  return a;
}

AppearanceGrads AppearanceGrads::ZerosLike(const ViewAppearance& appearance) {
  AppearanceGrads g;
  g.dL_dcolour_matrix.assign(appearance.colour_matrix.size(), 0.0);
  g.dL_dcolour_bias.assign(appearance.colour_bias.size(), 0.0);
  g.dL_din_shadow.assign(appearance.in_shadow.size(), 0.0);
  return g;
}

template <typename T>
SunRasterWindow ShadowLookupWindow(const util::Image<T>& altitude,
                                   const ShadowMapping& mapping,
                                   int full_width,
                                   int full_height,
                                   int margin) {
  EOGS_CHECK(full_width > 0 && full_height > 0 && margin >= 0);
  const int w = altitude.width(), h = altitude.height();
  const T* a = altitude.plane(0);
  // (u', v') is linear in the column and in a: per row, its extremes are at the first and last
  // column with the row's lowest and highest altitude. Samples outside the frame are not read,
  // so the extremes are clipped to it.
  const std::size_t num_chunks = util::NumChunks(h, kRowGrain);
  std::vector<std::array<double, 4>> chunk_box(num_chunks);  // min px, max px, min py, max py
  util::ParallelFor(h, kRowGrain, [&](std::size_t y0, std::size_t y1) {
    std::array<double, 4> box{HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
      const auto [lo, hi] = std::minmax_element(a + static_cast<std::size_t>(y) * w,
                                                a + static_cast<std::size_t>(y + 1) * w);
      for (const T alt : {*lo, *hi}) {
        for (const int x : {0, w - 1}) {
          T us, vs;
          SunCoordinates(mapping, x, y, w, h, alt, &us, &vs);
          const double px = (std::clamp(double(us), -1.0, 1.0) + 1) * full_width * 0.5 - 0.5;
          const double py = (std::clamp(double(vs), -1.0, 1.0) + 1) * full_height * 0.5 - 0.5;
          box = {std::min(box[0], px),
                 std::max(box[1], px),
                 std::min(box[2], py),
                 std::max(box[3], py)};
        }
      }
    }
    chunk_box[y0 / kRowGrain] = box;
  });
  std::array<double, 4> box{HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
  for (const auto& b : chunk_box)
    box = {std::min(box[0], b[0]),
           std::max(box[1], b[1]),
           std::min(box[2], b[2]),
           std::max(box[3], b[3])};
  SunRasterWindow window;
  window.full_width = full_width;
  window.full_height = full_height;
  if (!(box[0] <= box[1] && box[2] <= box[3])) {  // no row, or NaN altitudes: the whole raster
    window.full_width = 0;
    return window;
  }
  // Taps are floor(p) and floor(p) + 1.
  const auto first = [&](double p, int size) {
    return std::clamp(static_cast<int>(std::floor(p)) - margin, 0, size - 1);
  };
  const auto last = [&](double p, int size) {
    return std::clamp(static_cast<int>(std::floor(p)) + 1 + margin, 0, size - 1);
  };
  window.x0 = first(box[0], full_width);
  window.y0 = first(box[2], full_height);
  window.width = last(box[1], full_width) - window.x0 + 1;
  window.height = last(box[3], full_height) - window.y0 + 1;
  return window;
}

template <typename T>
void ShadowFactor(const util::Image<T>& altitude,
                  const util::Image<T>& sun_altitude,
                  const ShadowMapping& mapping,
                  util::Image<T>* shadow) {
  const int w = altitude.width(), h = altitude.height();
  const int ws = sun_altitude.width(), hs = sun_altitude.height();
  if (shadow->channels() != 1 || shadow->width() != w || shadow->height() != h)
    *shadow = util::Image<T>(1, h, w);
  const T* a = altitude.plane(0);
  const T* sun = sun_altitude.plane(0);
  T* l = shadow->plane(0);
  const SunRenderCoordinates<T> render(mapping.window, ws, hs);
  util::ParallelFor(h, kRowGrain, [&](std::size_t y0, std::size_t y1) {
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        T us, vs;
        SunCoordinates(mapping, x, y, w, h, a[i], &us, &vs);
        const T a_sun = InFrame(us, vs)
                            ? SampleBilinear(sun, ws, hs, render.U(us), render.V(vs)).value
                            : static_cast<T>(mapping.out_of_frame_altitude_m);
        const T delta = a[i] - a_sun;
        l[i] = std::exp(static_cast<T>(mapping.slope_per_m) * std::min(delta, T(0)));
      }
    }
  });
}

template <typename T>
void ShadowFactorBackward(const util::Image<T>& altitude,
                          const util::Image<T>& sun_altitude,
                          const ShadowMapping& mapping,
                          const util::Image<T>& dL_dshadow,
                          util::Image<T>* dL_daltitude,
                          util::Image<T>* dL_dsun_altitude) {
  const int w = altitude.width(), h = altitude.height();
  const int ws = sun_altitude.width(), hs = sun_altitude.height();
  const T* a = altitude.plane(0);
  const T* sun = sun_altitude.plane(0);
  const T* gl = dL_dshadow.plane(0);
  T* ga = dL_daltitude->plane(0);
  // dL/dΔ per pixel, kept for the serial scatter into the sun raster (deterministic, no races).
  std::vector<T> dL_ddelta(static_cast<std::size_t>(w) * h, T(0));
  const T du_da = static_cast<T>(-mapping.q_u / mapping.enlargement);
  const T dv_da = static_cast<T>(-mapping.q_v / mapping.enlargement);
  const T slope = static_cast<T>(mapping.slope_per_m);
  const SunRenderCoordinates<T> render(mapping.window, ws, hs);
  util::ParallelFor(h, kRowGrain, [&](std::size_t y0, std::size_t y1) {
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        T us, vs;
        SunCoordinates(mapping, x, y, w, h, a[i], &us, &vs);
        const bool in_frame = InFrame(us, vs);
        BilinearSample<T> s;
        s.value = static_cast<T>(mapping.out_of_frame_altitude_m);
        if (in_frame) {
          s = SampleBilinear(sun, ws, hs, render.U(us), render.V(vs));
          s.d_du *= render.su;  // d/d(full-raster u')
          s.d_dv *= render.sv;
        }
        const T delta = a[i] - s.value;
        if (delta >= T(0)) continue;  // lit: l = 1, no gradient (min(Δ, 0))
        const T g_delta = gl[i] * slope * std::exp(slope * delta);
        // Δ = a − a_sun(u'(a), v'(a)): direct term and the sampling-coordinate term.
        T g_a = g_delta;
        if (in_frame) {
          g_a -= g_delta * (s.d_du * du_da + s.d_dv * dv_da);
          dL_ddelta[i] = g_delta;
        }
        ga[i] += g_a;
      }
    }
  });
  T* gs = dL_dsun_altitude->plane(0);
  // Sun-raster rows row y may write: v' is linear in a, so its extremes are at the row's
  // altitude extremes (one row of margin each side for rounding).
  const auto target_span = [&](int y) {
    const auto [lo, hi] = std::minmax_element(a + static_cast<std::size_t>(y) * w,
                                              a + static_cast<std::size_t>(y + 1) * w);
    T u0, v_lo, v_hi;
    SunCoordinates(mapping, 0, y, w, h, *lo, &u0, &v_lo);
    SunCoordinates(mapping, 0, y, w, h, *hi, &u0, &v_hi);
    return SampledRowSpan(render.V(std::min(v_lo, v_hi)), render.V(std::max(v_lo, v_hi)), hs);
  };
  BandedParallelScatter(h, target_span, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        if (dL_ddelta[i] == T(0)) continue;
        T us, vs;
        SunCoordinates(mapping, x, y, w, h, a[i], &us, &vs);
        ScatterBilinear(gs, ws, hs, render.U(us), render.V(vs), -dL_ddelta[i]);
      }
    }
  });
}

namespace {

// The appearance parameters as T, laid out for the per-pixel kernels.
template <typename T, int D>
struct AppearanceCoefficients {
  T matrix[D][D];
  T bias[D];
  T in_shadow[D];
  explicit AppearanceCoefficients(const ViewAppearance& a) {
    for (int c = 0; c < D; ++c) {
      for (int k = 0; k < D; ++k) matrix[c][k] = static_cast<T>(a.colour_matrix[c * D + k]);
      bias[c] = static_cast<T>(a.colour_bias[c]);
      in_shadow[c] = static_cast<T>(a.in_shadow[c]);
    }
  }
};

// Pixels [begin, end) of ApplyAppearance for D channels (compile-time, so that the channel
// loops unroll and the pixel loop vectorises).
template <typename T, int D>
void ApplyAppearanceRange(const AppearanceCoefficients<T, D>& a,
                          const T* const* raw,
                          const T* l,
                          T* const* shaded,
                          std::size_t begin,
                          std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    for (int c = 0; c < D; ++c) {
      T cc = a.bias[c];
      for (int k = 0; k < D; ++k) cc += a.matrix[c][k] * raw[k][i];
      const T factor = l ? l[i] + (T(1) - l[i]) * a.in_shadow[c] : T(1);
      shaded[c][i] = cc * factor;
    }
  }
}

// Parameter-gradient sums of ApplyAppearanceBackward: [0, D²) matrix, [D², D² + D) bias,
// [D² + D, D² + 2D) γ.
constexpr std::size_t kAppearanceSums = 15;

template <typename T, int D>
std::array<double, kAppearanceSums> ApplyAppearanceBackwardRange(
    const AppearanceCoefficients<T, D>& a,
    const T* const* raw,
    const T* l,
    const T* const* dL_dshaded,
    T* const* dL_draw,
    T* dL_dshadow,
    std::size_t begin,
    std::size_t end) {
  double d_matrix[D][D] = {}, d_bias[D] = {}, d_in_shadow[D] = {};
  for (std::size_t i = begin; i < end; ++i) {
    T g_l = 0;
    for (int c = 0; c < D; ++c) {
      T cc = a.bias[c];
      for (int k = 0; k < D; ++k) cc += a.matrix[c][k] * raw[k][i];
      const T g = dL_dshaded[c][i];
      const T factor = l ? l[i] + (T(1) - l[i]) * a.in_shadow[c] : T(1);
      const T g_cc = g * factor;
      if (l) {
        d_in_shadow[c] += g * (T(1) - l[i]) * cc;
        g_l += g * cc * (T(1) - a.in_shadow[c]);
      }
      d_bias[c] += g_cc;
      for (int k = 0; k < D; ++k) {
        d_matrix[c][k] += g_cc * raw[k][i];
        if (dL_draw) dL_draw[k][i] += a.matrix[c][k] * g_cc;
      }
    }
    if (dL_dshadow) dL_dshadow[i] += g_l;
  }
  std::array<double, kAppearanceSums> sums{};
  for (int c = 0; c < D; ++c) {
    for (int k = 0; k < D; ++k) sums[c * D + k] = d_matrix[c][k];
    sums[D * D + c] = d_bias[c];
    sums[D * D + D + c] = d_in_shadow[c];
  }
  return sums;
}

template <typename T, int D>
void ApplyAppearanceD(const ViewAppearance& appearance,
                      const util::Image<T>& raw,
                      const T* l,
                      util::Image<T>* shaded) {
  const AppearanceCoefficients<T, D> a(appearance);
  const T* raw_planes[D];
  T* shaded_planes[D];
  for (int c = 0; c < D; ++c) {
    raw_planes[c] = raw.plane(c);
    shaded_planes[c] = shaded->plane(c);
  }
  util::ParallelFor(raw.plane_size(), 1 << 14, [&](std::size_t b, std::size_t e) {
    ApplyAppearanceRange<T, D>(a, raw_planes, l, shaded_planes, b, e);
  });
}

template <typename T, int D>
std::array<double, kAppearanceSums> ApplyAppearanceBackwardD(const ViewAppearance& appearance,
                                                             const util::Image<T>& raw,
                                                             const T* l,
                                                             const util::Image<T>& dL_dshaded,
                                                             util::Image<T>* dL_draw,
                                                             T* dL_dshadow) {
  const AppearanceCoefficients<T, D> a(appearance);
  const T* raw_planes[D];
  const T* grad_planes[D];
  T* draw_planes[D];
  for (int c = 0; c < D; ++c) {
    raw_planes[c] = raw.plane(c);
    grad_planes[c] = dL_dshaded.plane(c);
    draw_planes[c] = dL_draw ? dL_draw->plane(c) : nullptr;
  }
  return DeterministicSum<kAppearanceSums>(
      raw.plane_size(), 1 << 14, [&](std::size_t b, std::size_t e) {
        return ApplyAppearanceBackwardRange<T, D>(
            a, raw_planes, l, grad_planes, dL_draw ? draw_planes : nullptr, dL_dshadow, b, e);
      });
}

}  // namespace

template <typename T>
void ApplyAppearance(const ViewAppearance& appearance,
                     const util::Image<T>& raw,
                     const util::Image<T>* shadow,
                     util::Image<T>* shaded) {
  const int d = appearance.dim;
  EOGS_CHECK_EQ(raw.channels(), d);
  const int w = raw.width(), h = raw.height();
  if (shaded->channels() != d || shaded->width() != w || shaded->height() != h)
    *shaded = util::Image<T>(d, h, w);
  const T* l = shadow ? shadow->plane(0) : nullptr;
  switch (d) {
    case 1:
      return ApplyAppearanceD<T, 1>(appearance, raw, l, shaded);
    case 2:
      return ApplyAppearanceD<T, 2>(appearance, raw, l, shaded);
    case 3:
      return ApplyAppearanceD<T, 3>(appearance, raw, l, shaded);
  }
  EOGS_CHECK(false) << "appearance dimension " << d;
}

template <typename T>
void ApplyAppearanceBackward(const ViewAppearance& appearance,
                             const util::Image<T>& raw,
                             const util::Image<T>* shadow,
                             const util::Image<T>& dL_dshaded,
                             util::Image<T>* dL_draw,
                             util::Image<T>* dL_dshadow,
                             AppearanceGrads* grads) {
  const int d = appearance.dim;
  EOGS_CHECK_EQ(raw.channels(), d);
  EOGS_CHECK_EQ(dL_dshaded.channels(), d);
  const T* l = shadow ? shadow->plane(0) : nullptr;
  T* gl = (shadow && dL_dshadow) ? dL_dshadow->plane(0) : nullptr;
  std::array<double, kAppearanceSums> sums{};
  switch (d) {
    case 1:
      sums = ApplyAppearanceBackwardD<T, 1>(appearance, raw, l, dL_dshaded, dL_draw, gl);
      break;
    case 2:
      sums = ApplyAppearanceBackwardD<T, 2>(appearance, raw, l, dL_dshaded, dL_draw, gl);
      break;
    case 3:
      sums = ApplyAppearanceBackwardD<T, 3>(appearance, raw, l, dL_dshaded, dL_draw, gl);
      break;
    default:
      EOGS_CHECK(false) << "appearance dimension " << d;
  }
  for (int c = 0; c < d; ++c) {
    for (int k = 0; k < d; ++k) grads->dL_dcolour_matrix[c * d + k] += sums[c * d + k];
    grads->dL_dcolour_bias[c] += sums[d * d + c];
    if (l) grads->dL_din_shadow[c] += sums[d * d + d + c];
  }
}

ViewAppearance AverageAppearance(const std::vector<ViewAppearance>& appearances) {
  EOGS_CHECK(!appearances.empty());
  ViewAppearance mean = appearances.front();
  for (std::size_t v = 1; v < appearances.size(); ++v) {
    EOGS_CHECK_EQ(appearances[v].dim, mean.dim);
    for (std::size_t i = 0; i < mean.colour_matrix.size(); ++i)
      mean.colour_matrix[i] += appearances[v].colour_matrix[i];
    for (int c = 0; c < mean.dim; ++c) {
      mean.colour_bias[c] += appearances[v].colour_bias[c];
      mean.in_shadow[c] += appearances[v].in_shadow[c];
    }
  }
  const double inv = 1.0 / static_cast<double>(appearances.size());
  for (double& x : mean.colour_matrix) x *= inv;
  for (int c = 0; c < mean.dim; ++c) {
    mean.colour_bias[c] *= inv;
    mean.in_shadow[c] *= inv;
  }
  return mean;
}

#define EOGS_INSTANTIATE_APPEARANCE(T)                                                       \
  template SunRasterWindow ShadowLookupWindow<T>(                                            \
      const util::Image<T>&, const ShadowMapping&, int, int, int);                           \
  template void ShadowFactor<T>(                                                             \
      const util::Image<T>&, const util::Image<T>&, const ShadowMapping&, util::Image<T>*);  \
  template void ShadowFactorBackward<T>(const util::Image<T>&,                               \
                                        const util::Image<T>&,                               \
                                        const ShadowMapping&,                                \
                                        const util::Image<T>&,                               \
                                        util::Image<T>*,                                     \
                                        util::Image<T>*);                                    \
  template void ApplyAppearance<T>(                                                          \
      const ViewAppearance&, const util::Image<T>&, const util::Image<T>*, util::Image<T>*); \
  template void ApplyAppearanceBackward<T>(const ViewAppearance&,                            \
                                           const util::Image<T>&,                            \
                                           const util::Image<T>*,                            \
                                           const util::Image<T>&,                            \
                                           util::Image<T>*,                                  \
                                           util::Image<T>*,                                  \
                                           AppearanceGrads*);
EOGS_INSTANTIATE_APPEARANCE(float)
EOGS_INSTANTIATE_APPEARANCE(double)
#undef EOGS_INSTANTIATE_APPEARANCE

}  // namespace eogs::train
