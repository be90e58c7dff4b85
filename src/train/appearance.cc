#include "train/appearance.h"

#include "train/bilinear.h"
#include "train/reduce.h"
#include "util/check.h"

#include <algorithm>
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
  util::ParallelFor(h, kRowGrain, [&](std::size_t y0, std::size_t y1) {
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        T us, vs;
        SunCoordinates(mapping, x, y, w, h, a[i], &us, &vs);
        const T a_sun = InFrame(us, vs) ? SampleBilinear(sun, ws, hs, us, vs).value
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
  util::ParallelFor(h, kRowGrain, [&](std::size_t y0, std::size_t y1) {
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        T us, vs;
        SunCoordinates(mapping, x, y, w, h, a[i], &us, &vs);
        const bool in_frame = InFrame(us, vs);
        BilinearSample<T> s;
        s.value = static_cast<T>(mapping.out_of_frame_altitude_m);
        if (in_frame) s = SampleBilinear(sun, ws, hs, us, vs);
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
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (dL_ddelta[i] == T(0)) continue;
      T us, vs;
      SunCoordinates(mapping, x, y, w, h, a[i], &us, &vs);
      ScatterBilinear(gs, ws, hs, us, vs, -dL_ddelta[i]);
    }
  }
}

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
  const std::size_t plane = raw.plane_size();
  const T* l = shadow ? shadow->plane(0) : nullptr;
  util::ParallelFor(plane, 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      for (int c = 0; c < d; ++c) {
        T cc = static_cast<T>(appearance.colour_bias[c]);
        for (int k = 0; k < d; ++k)
          cc += static_cast<T>(appearance.colour_matrix[c * d + k]) * raw.plane(k)[i];
        const T factor = l ? l[i] + (T(1) - l[i]) * static_cast<T>(appearance.in_shadow[c]) : T(1);
        shaded->plane(c)[i] = cc * factor;
      }
    }
  });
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
  const std::size_t plane = raw.plane_size();
  const T* l = shadow ? shadow->plane(0) : nullptr;
  T* gl = (shadow && dL_dshadow) ? dL_dshadow->plane(0) : nullptr;
  // Parameter gradients: [0, d²) matrix, [d², d² + d) bias, [d² + d, d² + 2d) γ.
  const auto sums = DeterministicSum<15>(plane, 1 << 14, [&](std::size_t b, std::size_t e) {
    std::array<double, 15> acc{};
    for (std::size_t i = b; i < e; ++i) {
      T g_l = 0;
      for (int c = 0; c < d; ++c) {
        T cc = static_cast<T>(appearance.colour_bias[c]);
        for (int k = 0; k < d; ++k)
          cc += static_cast<T>(appearance.colour_matrix[c * d + k]) * raw.plane(k)[i];
        const T g = dL_dshaded.plane(c)[i];
        const T gamma = static_cast<T>(appearance.in_shadow[c]);
        const T factor = l ? l[i] + (T(1) - l[i]) * gamma : T(1);
        const T g_cc = g * factor;
        if (l) {
          acc[d * d + d + c] += g * (T(1) - l[i]) * cc;
          g_l += g * cc * (T(1) - gamma);
        }
        acc[d * d + c] += g_cc;
        for (int k = 0; k < d; ++k) {
          acc[c * d + k] += g_cc * raw.plane(k)[i];
          if (dL_draw)
            dL_draw->plane(k)[i] += static_cast<T>(appearance.colour_matrix[c * d + k]) * g_cc;
        }
      }
      if (gl) gl[i] += g_l;
    }
    return acc;
  });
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
