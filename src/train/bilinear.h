// Bilinear sampling of a raster plane at normalised image coordinates, with zero padding, its
// derivative w.r.t. the coordinates and its adjoint (scatter) w.r.t. the raster values. Pixel
// convention of camera/pixel_convention.h: the centre of pixel i is at u = (2i + 1)/W − 1, so
// the continuous pixel coordinate of u is ((u + 1)·W − 1)/2 (the reference's linspace grid is
// not used; METHOD §3.1).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

namespace eogs::train {

// Normalised coordinate of the centre of pixel `index` on an axis of `size` pixels.
inline double PixelCentreNormalized(int index, int size) {
  return (2.0 * index + 1.0) / size - 1.0;
}

template <typename T>
struct BilinearSample {
  T value = 0;
  T d_du = 0;  // d value / d u (normalised)
  T d_dv = 0;  // d value / d v (normalised)
};

// Taps of a sample: pixel (x0, y0) and its 3 neighbours with weights (1−fx)(1−fy), fx(1−fy),
// (1−fx)fy, fx·fy; taps outside the raster are zero (grid_sample's zero padding).
template <typename T>
struct BilinearTaps {
  int x0 = 0;
  int y0 = 0;
  T fx = 0;
  T fy = 0;
};

template <typename T>
inline BilinearTaps<T> TapsAt(T u, T v, int width, int height) {
  const T px = ((u + T(1)) * T(width) - T(1)) * T(0.5);
  const T py = ((v + T(1)) * T(height) - T(1)) * T(0.5);
  BilinearTaps<T> taps;
  const T fx0 = std::floor(px);
  const T fy0 = std::floor(py);
  taps.x0 = static_cast<int>(fx0);
  taps.y0 = static_cast<int>(fy0);
  taps.fx = px - fx0;
  taps.fy = py - fy0;
  return taps;
}

template <typename T>
inline T TapValue(const T* plane, int width, int height, int x, int y) {
  return (x >= 0 && y >= 0 && x < width && y < height) ? plane[y * width + x] : T(0);
}

// Value and coordinate derivatives of `plane` ([height, width]) at (u, v).
template <typename T>
inline BilinearSample<T> SampleBilinear(const T* plane, int width, int height, T u, T v) {
  const BilinearTaps<T> t = TapsAt(u, v, width, height);
  T v00, v10, v01, v11;
  if (t.x0 >= 0 && t.y0 >= 0 && t.x0 + 1 < width && t.y0 + 1 < height) {  // no zero padding
    const T* r0 = plane + static_cast<std::ptrdiff_t>(t.y0) * width + t.x0;
    v00 = r0[0];
    v10 = r0[1];
    v01 = r0[width];
    v11 = r0[width + 1];
  } else {
    v00 = TapValue(plane, width, height, t.x0, t.y0);
    v10 = TapValue(plane, width, height, t.x0 + 1, t.y0);
    v01 = TapValue(plane, width, height, t.x0, t.y0 + 1);
    v11 = TapValue(plane, width, height, t.x0 + 1, t.y0 + 1);
  }
  BilinearSample<T> s;
  s.value = (T(1) - t.fy) * ((T(1) - t.fx) * v00 + t.fx * v10) +
            t.fy * ((T(1) - t.fx) * v01 + t.fx * v11);
  const T d_dpx = (T(1) - t.fy) * (v10 - v00) + t.fy * (v11 - v01);
  const T d_dpy = (T(1) - t.fx) * (v01 - v00) + t.fx * (v11 - v10);
  s.d_du = d_dpx * T(0.5) * T(width);
  s.d_dv = d_dpy * T(0.5) * T(height);
  return s;
}

// The raster rows the taps of samples with v in [v_low, v_high] can touch on an axis of `size`
// pixels, one row of margin each side (for rounding), clipped to [−1, size].
template <typename T>
inline std::pair<int, int> SampledRowSpan(T v_low, T v_high, int size) {
  const T p_low = ((v_low + T(1)) * T(size) - T(1)) * T(0.5);
  const T p_high = ((v_high + T(1)) * T(size) - T(1)) * T(0.5);
  if (!(p_low <= p_high)) return {-1, size};  // NaN: the whole raster
  const T lo = std::clamp(std::floor(p_low) - T(1), T(-1), T(size));
  const T hi = std::clamp(std::floor(p_high) + T(2), T(-1), T(size));
  return {static_cast<int>(lo), static_cast<int>(hi)};
}

// Adjoint of SampleBilinear w.r.t. the raster: adds `grad` · (tap weight) to each in-raster tap.
template <typename T>
inline void ScatterBilinear(T* plane, int width, int height, T u, T v, T grad) {
  const BilinearTaps<T> t = TapsAt(u, v, width, height);
  const T w[4] = {
      (T(1) - t.fx) * (T(1) - t.fy), t.fx * (T(1) - t.fy), (T(1) - t.fx) * t.fy, t.fx * t.fy};
  if (t.x0 >= 0 && t.y0 >= 0 && t.x0 + 1 < width && t.y0 + 1 < height) {  // all 4 taps inside
    T* r0 = plane + static_cast<std::ptrdiff_t>(t.y0) * width + t.x0;
    r0[0] += grad * w[0];
    r0[1] += grad * w[1];
    r0[width] += grad * w[2];
    r0[width + 1] += grad * w[3];
    return;
  }
  const int xs[4] = {t.x0, t.x0 + 1, t.x0, t.x0 + 1};
  const int ys[4] = {t.y0, t.y0, t.y0 + 1, t.y0 + 1};
  for (int k = 0; k < 4; ++k) {
    if (xs[k] >= 0 && ys[k] >= 0 && xs[k] < width && ys[k] < height)
      plane[ys[k] * width + xs[k]] += grad * w[k];
  }
}

}  // namespace eogs::train
