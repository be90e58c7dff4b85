#include "train/view_consistency.h"

#include "train/banded_scatter.h"
#include "train/bilinear.h"
#include "train/reduce.h"
#include "util/check.h"

#include <algorithm>
#include <cmath>

namespace eogs::train {

camera::AffineCamera PerturbedCamera(const camera::AffineCamera& view,
                                     double delta_u,
                                     double delta_v) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m(0, 2) = delta_u;
  m(1, 2) = delta_v;
  camera::AffineCamera perturbed = view;
  perturbed.A = m * view.A;
  return perturbed;
}

template <typename T>
ViewConsistencyValue ViewConsistencyLoss(const util::Image<T>& raw,
                                         const util::Image<T>& altitude,
                                         const util::Image<T>& perturbed_raw,
                                         const util::Image<T>& perturbed_altitude,
                                         const ViewConsistencyOptions& options,
                                         const ViewConsistencyGrads<T>& grads) {
  const int d = raw.channels();
  const int w = raw.width(), h = raw.height();
  const int pw = perturbed_raw.width(), ph = perturbed_raw.height();
  EOGS_CHECK(perturbed_raw.channels() == d && altitude.width() == w && altitude.height() == h &&
             perturbed_altitude.width() == pw && perturbed_altitude.height() == ph);
  const std::size_t plane = raw.plane_size();
  const T* a = altitude.plane(0);
  const T* pa = perturbed_altitude.plane(0);
  const T du = static_cast<T>(options.delta_u), dv = static_cast<T>(options.delta_v);

  // Pass 1: the mask and the two sums (the mask is detached: it only selects pixels).
  std::vector<std::uint8_t> mask(plane, 0);
  const auto sums = DeterministicSum<3>(h, 8, [&](std::size_t y0, std::size_t y1) {
    std::array<double, 3> acc{};  // Σ m|Δa|, Σ m Σ_c |Δrgb|, Σ m
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const T u2 = static_cast<T>(PixelCentreNormalized(x, w)) + du * a[i];
        const T v2 = static_cast<T>(PixelCentreNormalized(y, h)) + dv * a[i];
        if (!(std::abs(u2) < T(1) && std::abs(v2) < T(1))) continue;
        const T a_s = SampleBilinear(pa, pw, ph, u2, v2).value;
        const T diff = a[i] - a_s;
        if (!(std::abs(diff) < static_cast<T>(options.altitude_tolerance_m))) continue;
        mask[i] = 1;
        acc[0] += std::abs(diff);
        for (int c = 0; c < d; ++c)
          acc[1] += std::abs(raw.plane(c)[i] -
                             SampleBilinear(perturbed_raw.plane(c), pw, ph, u2, v2).value);
        acc[2] += 1;
      }
    }
    return acc;
  });
  ViewConsistencyValue value;
  value.num_valid = static_cast<std::int64_t>(sums[2]);
  if (value.num_valid == 0) return value;
  value.altitude_m = sums[0] / sums[2];
  value.colour = sums[1] / sums[2];

  // Pass 2: gradients. Per-pixel terms in parallel; scatters into the perturbed render serially.
  const T g_ec = static_cast<T>(options.weight_altitude / sums[2]);
  const T g_cc = static_cast<T>(options.weight_colour / sums[2]);
  const auto sign = [](T x) { return x > 0 ? T(1) : (x < 0 ? T(-1) : T(0)); };
  const bool need_scatter = grads.dL_dperturbed_raw || grads.dL_dperturbed_altitude;
  // Per pixel: dL/d(sampled altitude), and dL/d(sampled colour) per channel.
  std::vector<T> g_sample(need_scatter ? plane * (1 + d) : 0, T(0));
  util::ParallelFor(h, 8, [&](std::size_t y0, std::size_t y1) {
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        if (!mask[i]) continue;
        const T u2 = static_cast<T>(PixelCentreNormalized(x, w)) + du * a[i];
        const T v2 = static_cast<T>(PixelCentreNormalized(y, h)) + dv * a[i];
        const BilinearSample<T> sa = SampleBilinear(pa, pw, ph, u2, v2);
        const T ga = g_ec * sign(a[i] - sa.value);  // dL/da direct, −dL/da_s
        // d/da of the reprojection: u' = u + δ_u·a, v' = v + δ_v·a.
        T g_coord = -ga * (sa.d_du * du + sa.d_dv * dv);
        T g_direct = ga;
        if (need_scatter) g_sample[i * (1 + d)] = -ga;
        for (int c = 0; c < d; ++c) {
          const BilinearSample<T> sc = SampleBilinear(perturbed_raw.plane(c), pw, ph, u2, v2);
          const T gc = g_cc * sign(raw.plane(c)[i] - sc.value);
          if (grads.dL_draw) grads.dL_draw->plane(c)[i] += gc;
          g_coord += -gc * (sc.d_du * du + sc.d_dv * dv);
          if (need_scatter) g_sample[i * (1 + d) + 1 + c] = -gc;
        }
        if (grads.dL_daltitude) grads.dL_daltitude->plane(0)[i] += g_direct + g_coord;
      }
    }
  });
  if (need_scatter) {
    // Perturbed-render rows row y may write: v' = v + δ_v·a is linear in a.
    const auto target_span = [&](int y) {
      const auto [lo, hi] = std::minmax_element(a + static_cast<std::size_t>(y) * w,
                                                a + static_cast<std::size_t>(y + 1) * w);
      const T v = static_cast<T>(PixelCentreNormalized(y, h));
      const T v_lo = v + dv * *lo, v_hi = v + dv * *hi;
      return SampledRowSpan(std::min(v_lo, v_hi), std::max(v_lo, v_hi), ph);
    };
    BandedParallelScatter(h, target_span, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          if (!mask[i]) continue;
          const T u2 = static_cast<T>(PixelCentreNormalized(x, w)) + du * a[i];
          const T v2 = static_cast<T>(PixelCentreNormalized(y, h)) + dv * a[i];
          if (grads.dL_dperturbed_altitude)
            ScatterBilinear(
                grads.dL_dperturbed_altitude->plane(0), pw, ph, u2, v2, g_sample[i * (1 + d)]);
          if (grads.dL_dperturbed_raw)
            for (int c = 0; c < d; ++c)
              ScatterBilinear(
                  grads.dL_dperturbed_raw->plane(c), pw, ph, u2, v2, g_sample[i * (1 + d) + 1 + c]);
        }
      }
    });
  }
  return value;
}

template ViewConsistencyValue ViewConsistencyLoss<float>(const util::Image<float>&,
                                                         const util::Image<float>&,
                                                         const util::Image<float>&,
                                                         const util::Image<float>&,
                                                         const ViewConsistencyOptions&,
                                                         const ViewConsistencyGrads<float>&);
template ViewConsistencyValue ViewConsistencyLoss<double>(const util::Image<double>&,
                                                          const util::Image<double>&,
                                                          const util::Image<double>&,
                                                          const util::Image<double>&,
                                                          const ViewConsistencyOptions&,
                                                          const ViewConsistencyGrads<double>&);

}  // namespace eogs::train
