#include "splat/bilinear_sampler.h"

#include "camera/pixel_convention.h"
#include "util/check.h"
#include "util/parallel.h"

#include <algorithm>
#include <cmath>

namespace eogs::splat {
namespace {

// The four taps of one sample: indices (−1 = reads zero), weights, and d(weights)/d(u, v).
struct Taps {
  bool fill = false;                // out of range with a fill value: constant output, no gradient
  int index[4] = {-1, -1, -1, -1};  // (x0,y0), (x1,y0), (x0,y1), (x1,y1) as y·W + x
  double weight[4] = {};
  double dweight_du[4] = {};
  double dweight_dv[4] = {};
};

// One axis: continuous pixel coordinate of normalised `u`, its two taps and the interpolation
// fraction, d(fraction)/du (0 where the border clamp is active).
struct Axis {
  int i0 = 0, i1 = 0;
  bool valid0 = false, valid1 = false;
  double frac = 0.0, dfrac_du = 0.0;
};

Axis MakeAxis(double u, int size, SamplerPadding padding) {
  Axis a;
  double p = camera::PixelFromNormalized(u, size);
  a.dfrac_du = camera::PixelsPerNormalizedUnit(size);
  if (padding == SamplerPadding::kBorder) {
    if (p <= 0.0 || p >= size - 1.0) a.dfrac_du = 0.0;
    p = std::clamp(p, 0.0, size - 1.0);
  }
  const double f = std::floor(p);
  a.i0 = static_cast<int>(f);
  a.i1 = a.i0 + 1;
  a.frac = p - f;
  if (padding == SamplerPadding::kBorder) a.i1 = std::min(a.i1, size - 1);
  a.valid0 = a.i0 >= 0 && a.i0 < size;
  a.valid1 = a.i1 >= 0 && a.i1 < size;
  return a;
}

Taps MakeTaps(double u, double v, int width, int height, const SamplerOptions& options) {
  Taps t;
  const bool finite = std::isfinite(u) && std::isfinite(v);
  if (!finite || std::abs(u) > 1.0 || std::abs(v) > 1.0) {
    if (options.out_of_range_value.has_value() || !finite) {
      t.fill = options.out_of_range_value.has_value();
      return t;  // no taps: value 0 or the fill value
    }
  }
  const Axis ax = MakeAxis(u, width, options.padding);
  const Axis ay = MakeAxis(v, height, options.padding);
  const int xs[4] = {ax.i0, ax.i1, ax.i0, ax.i1};
  const int ys[4] = {ay.i0, ay.i0, ay.i1, ay.i1};
  const bool ok[4] = {ax.valid0 && ay.valid0,
                      ax.valid1 && ay.valid0,
                      ax.valid0 && ay.valid1,
                      ax.valid1 && ay.valid1};
  const double wx[4] = {1.0 - ax.frac, ax.frac, 1.0 - ax.frac, ax.frac};
  const double wy[4] = {1.0 - ay.frac, 1.0 - ay.frac, ay.frac, ay.frac};
  const double dwx[4] = {-ax.dfrac_du, ax.dfrac_du, -ax.dfrac_du, ax.dfrac_du};
  const double dwy[4] = {-ay.dfrac_du, -ay.dfrac_du, ay.dfrac_du, ay.dfrac_du};
  for (int k = 0; k < 4; ++k) {
    if (!ok[k]) continue;
    t.index[k] = ys[k] * width + xs[k];
    t.weight[k] = wx[k] * wy[k];
    t.dweight_du[k] = dwx[k] * wy[k];
    t.dweight_dv[k] = wx[k] * dwy[k];
  }
  return t;
}

void CheckUv(const util::ImageF& uv) { EOGS_CHECK_EQ(uv.channels(), 2) << "uv must be [2, H, W]"; }

}  // namespace

util::ImageF SampleBilinear(const util::ImageF& image,
                            const util::ImageF& uv,
                            const SamplerOptions& options) {
  CheckUv(uv);
  const int channels = image.channels();
  util::ImageF out(channels, uv.height(), uv.width());
  const std::size_t m = uv.plane_size();
  util::ParallelFor(m, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Taps t =
          MakeTaps(uv.plane(0)[i], uv.plane(1)[i], image.width(), image.height(), options);
      for (int c = 0; c < channels; ++c) {
        double value = t.fill ? *options.out_of_range_value : 0.0;
        const float* plane = image.plane(c);
        for (int k = 0; k < 4; ++k) {
          if (t.index[k] >= 0) value += t.weight[k] * plane[t.index[k]];
        }
        out.plane(c)[i] = static_cast<float>(value);
      }
    }
  });
  return out;
}

void SampleBilinearBackward(const util::ImageF& image,
                            const util::ImageF& uv,
                            const SamplerOptions& options,
                            const util::ImageF& dL_dout,
                            util::ImageF* dL_dimage,
                            util::ImageF* dL_duv) {
  CheckUv(uv);
  const int channels = image.channels();
  EOGS_CHECK(dL_dout.channels() == channels && dL_dout.height() == uv.height() &&
             dL_dout.width() == uv.width())
      << "dL_dout must be [C, Hq, Wq]";
  const std::size_t m = uv.plane_size();
  if (dL_duv != nullptr) {
    EOGS_CHECK(dL_duv->channels() == 2 && dL_duv->plane_size() == m);
    util::ParallelFor(m, 4096, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        const Taps t =
            MakeTaps(uv.plane(0)[i], uv.plane(1)[i], image.width(), image.height(), options);
        double du = 0.0, dv = 0.0;
        for (int c = 0; c < channels; ++c) {
          const double g = dL_dout.plane(c)[i];
          const float* plane = image.plane(c);
          for (int k = 0; k < 4; ++k) {
            if (t.index[k] < 0) continue;
            du += g * t.dweight_du[k] * plane[t.index[k]];
            dv += g * t.dweight_dv[k] * plane[t.index[k]];
          }
        }
        dL_duv->plane(0)[i] += static_cast<float>(du);
        dL_duv->plane(1)[i] += static_cast<float>(dv);
      }
    });
  }
  if (dL_dimage != nullptr) {
    EOGS_CHECK(dL_dimage->channels() == channels && dL_dimage->height() == image.height() &&
               dL_dimage->width() == image.width());
    // Scatter in sample order (one pass per channel, in parallel over channels only), so the
    // result is independent of the thread count.
    util::ParallelFor(channels, 1, [&](std::size_t c_begin, std::size_t c_end) {
      for (std::size_t c = c_begin; c < c_end; ++c) {
        float* grad = dL_dimage->plane(static_cast<int>(c));
        const float* upstream = dL_dout.plane(static_cast<int>(c));
        for (std::size_t i = 0; i < m; ++i) {
          const Taps t =
              MakeTaps(uv.plane(0)[i], uv.plane(1)[i], image.width(), image.height(), options);
          for (int k = 0; k < 4; ++k) {
            if (t.index[k] >= 0) grad[t.index[k]] += static_cast<float>(t.weight[k] * upstream[i]);
          }
        }
      }
    });
  }
}

}  // namespace eogs::splat
