#include "train/losses.h"

#include "train/reduce.h"
#include "util/check.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace eogs::train {
namespace {

constexpr std::size_t kRowGrain = 8;  // rows per parallel chunk

template <typename T>
void CheckSameShape(const util::Image<T>& a, const util::Image<T>& b) {
  EOGS_CHECK(a.channels() == b.channels() && a.height() == b.height() && a.width() == b.width())
      << "shape [" << a.channels() << "," << a.height() << "," << a.width() << "] vs ["
      << b.channels() << "," << b.height() << "," << b.width() << "]";
}

std::vector<double> GaussianKernel(int window, double sigma) {
  std::vector<double> kernel(window);
  const int r = window / 2;
  double sum = 0;
  for (int i = 0; i < window; ++i) {
    kernel[i] = std::exp(-double((i - r) * (i - r)) / (2 * sigma * sigma));
    sum += kernel[i];
  }
  for (double& k : kernel) k /= sum;
  return kernel;
}

// Same-size correlation of one H×W plane with the separable window kernel⊗kernel, zero padding
// (the kernel is symmetric, so this is also its own adjoint). `tmp` is H×W scratch.
template <typename T>
void GaussianFilter(
    const T* in, int height, int width, const std::vector<T>& kernel, T* tmp, T* out) {
  const int k_size = static_cast<int>(kernel.size());
  const int r = k_size / 2;
  util::ParallelFor(height, kRowGrain, [&](std::size_t y0, std::size_t y1) {
    for (std::size_t y = y0; y < y1; ++y) {
      const T* row = in + y * width;
      T* t = tmp + y * width;
      std::fill(t, t + width, T(0));
      // Tap k reads row[x + k − r]; the valid x range keeps it inside the row (zero padding).
      for (int k = 0; k < k_size; ++k) {
        const int x0 = std::max(0, r - k);
        const int x1 = std::min(width, width + r - k);
        const T g = kernel[k];
        for (int x = x0; x < x1; ++x) t[x] += g * row[x + k - r];
      }
    }
  });
  util::ParallelFor(height, kRowGrain, [&](std::size_t y0, std::size_t y1) {
    for (std::size_t y = y0; y < y1; ++y) {
      T* o = out + y * width;
      std::fill(o, o + width, T(0));
      const int yi = static_cast<int>(y);
      const int k0 = std::max(0, r - yi);
      const int k1 = std::min(k_size, height - yi + r);
      for (int k = k0; k < k1; ++k) {
        const T* t = tmp + static_cast<std::size_t>(yi + k - r) * width;
        const T g = kernel[k];
        for (int x = 0; x < width; ++x) o[x] += g * t[x];
      }
    }
  });
}

}  // namespace

template <typename T>
double L1Loss(const util::Image<T>& pred,
              const util::Image<T>& target,
              double weight,
              util::Image<T>* dL_dpred) {
  CheckSameShape(pred, target);
  const std::size_t n = pred.data().size();
  if (n == 0) return 0;
  if (dL_dpred) CheckSameShape(pred, *dL_dpred);
  const T* p = pred.data().data();
  const T* t = target.data().data();
  T* g = dL_dpred ? dL_dpred->data().data() : nullptr;
  const T step = static_cast<T>(weight / static_cast<double>(n));
  std::vector<T> abs_diff_buffer(n);
  T* abs_diff = abs_diff_buffer.data();
  const auto sum = DeterministicSum<1>(n, 1 << 14, [=](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) abs_diff[i] = std::abs(p[i] - t[i]);
    if (g) {
      for (std::size_t i = b; i < e; ++i) {
        const T d = p[i] - t[i];
        const T sign_step = d > 0 ? step : T(0);
        g[i] += d < 0 ? -step : sign_step;
      }
    }
    return std::array<double, 1>{SumAsDouble(abs_diff + b, e - b)};
  });
  return sum[0] / static_cast<double>(n);
}

namespace {

template <typename T>
std::vector<T> SsimKernel(const SsimOptions& options) {
  EOGS_CHECK(options.window >= 1 && options.window % 2 == 1) << options.window;
  std::vector<T> kernel;
  for (double k : GaussianKernel(options.window, options.sigma)) kernel.push_back(T(k));
  return kernel;
}

// out[i] = a[i]·b[i] over a plane, in parallel.
template <typename T>
void Product(const T* a, const T* b, std::size_t n, T* out) {
  util::ParallelFor(n, 1 << 14, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) out[i] = a[i] * b[i];
  });
}

}  // namespace

template <typename T>
SsimTargetMoments<T> ComputeSsimTargetMoments(const util::Image<T>& target,
                                              const SsimOptions& options) {
  const std::vector<T> kernel = SsimKernel<T>(options);
  const int h = target.height(), w = target.width();
  const std::size_t plane = target.plane_size();
  SsimTargetMoments<T> m;
  m.window = options.window;
  m.sigma = options.sigma;
  m.mean = util::Image<T>(target.channels(), h, w);
  m.mean_square = util::Image<T>(target.channels(), h, w);
  std::vector<T> yy(plane), tmp(plane);
  for (int c = 0; c < target.channels(); ++c) {
    const T* y = target.plane(c);
    Product(y, y, plane, yy.data());
    GaussianFilter(y, h, w, kernel, tmp.data(), m.mean.plane(c));
    GaussianFilter(yy.data(), h, w, kernel, tmp.data(), m.mean_square.plane(c));
  }
  return m;
}

template <typename T>
double Ssim(const util::Image<T>& pred,
            const util::Image<T>& target,
            const SsimOptions& options,
            double weight,
            util::Image<T>* dSsim_dpred,
            const SsimTargetMoments<T>* target_moments) {
  CheckSameShape(pred, target);
  if (dSsim_dpred) CheckSameShape(pred, *dSsim_dpred);
  if (target_moments) {
    CheckSameShape(target, target_moments->mean);
    CheckSameShape(target, target_moments->mean_square);
    EOGS_CHECK(target_moments->window == options.window && target_moments->sigma == options.sigma)
        << "target moments of another SSIM window";
  }
  const int h = pred.height();
  const int w = pred.width();
  const std::size_t plane = pred.plane_size();
  if (plane == 0 || pred.channels() == 0) return 0;
  const std::vector<T> kernel = SsimKernel<T>(options);
  const T c1 = T(options.c1);
  const T c2 = T(options.c2);
  const double num_values = static_cast<double>(plane) * pred.channels();
  const T scale = static_cast<T>(weight / num_values);

  // Per channel: moments μx, μy, E[x²], E[y²], E[xy] (the 5 filtered maps of Wang et al.); the
  // target's two come from `target_moments` when given.
  SsimTargetMoments<T> own_moments;
  if (!target_moments) {
    own_moments = ComputeSsimTargetMoments(target, options);
    target_moments = &own_moments;
  }
  std::vector<T> xx(plane), xy(plane), tmp(plane);
  std::vector<T> mx(plane), exx(plane), exy(plane);
  std::vector<T> d_mx, d_exx, d_exy;
  if (dSsim_dpred) {
    d_mx.resize(plane);
    d_exx.resize(plane);
    d_exy.resize(plane);
  }
  double total = 0;
  for (int c = 0; c < pred.channels(); ++c) {
    const T* x = pred.plane(c);
    const T* y = target.plane(c);
    const T* my = target_moments->mean.plane(c);
    const T* eyy = target_moments->mean_square.plane(c);
    Product(x, x, plane, xx.data());
    Product(x, y, plane, xy.data());
    GaussianFilter(x, h, w, kernel, tmp.data(), mx.data());
    GaussianFilter(xx.data(), h, w, kernel, tmp.data(), exx.data());
    GaussianFilter(xy.data(), h, w, kernel, tmp.data(), exy.data());
    T* ssim_map = tmp.data();  // free until the backward filters
    // Raw pointers captured by value: the loop vectorises (no reloads through the vectors).
    const T *mx_p = mx.data(), *exx_p = exx.data(), *exy_p = exy.data();
    T *d_mx_p = d_mx.data(), *d_exx_p = d_exx.data(), *d_exy_p = d_exy.data();
    const bool backward = dSsim_dpred != nullptr;
    const auto sum = DeterministicSum<1>(plane, 1 << 14, [=](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const T mux = mx_p[i], muy = my[i];
        const T sxx = exx_p[i] - mux * mux;
        const T syy = eyy[i] - muy * muy;
        const T sxy = exy_p[i] - mux * muy;
        const T a1 = 2 * mux * muy + c1;
        const T a2 = 2 * sxy + c2;
        const T b1 = mux * mux + muy * muy + c1;
        const T b2 = sxx + syy + c2;
        const T s = a1 * a2 / (b1 * b2);
        ssim_map[i] = s;
        if (backward) {
          // ∂S/∂μx, ∂S/∂E[x²], ∂S/∂E[xy] with σ's expressed through the moments.
          const T inv = T(1) / (b1 * b2);
          d_mx_p[i] =
              scale * ((2 * muy * a2 - 2 * muy * a1) * inv - s * 2 * mux / b1 + s * 2 * mux / b2);
          d_exx_p[i] = scale * (-s / b2);
          d_exy_p[i] = scale * (2 * a1 * inv);
        }
      }
      return std::array<double, 1>{SumAsDouble(ssim_map + b, e - b)};
    });
    total += sum[0];
    if (dSsim_dpred) {
      // Back through the filters (self-adjoint), then the products x², x·y.
      GaussianFilter(d_mx.data(), h, w, kernel, tmp.data(), mx.data());
      GaussianFilter(d_exx.data(), h, w, kernel, tmp.data(), exx.data());
      GaussianFilter(d_exy.data(), h, w, kernel, tmp.data(), exy.data());
      T* g = dSsim_dpred->plane(c);
      util::ParallelFor(plane, 1 << 14, [=](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) g[i] += mx_p[i] + 2 * x[i] * exx_p[i] + y[i] * exy_p[i];
      });
    }
  }
  return total / num_values;
}

template <typename T>
PhotometricLossValue PhotometricLoss(const util::Image<T>& pred,
                                     const util::Image<T>& target,
                                     double lambda_dssim,
                                     const SsimOptions& ssim_options,
                                     double weight,
                                     util::Image<T>* dL_dpred,
                                     const SsimTargetMoments<T>* target_moments) {
  PhotometricLossValue value;
  value.l1 = L1Loss(pred, target, weight * (1 - lambda_dssim), dL_dpred);
  value.ssim = Ssim(pred, target, ssim_options, -weight * lambda_dssim, dL_dpred, target_moments);
  value.total = (1 - lambda_dssim) * value.l1 + lambda_dssim * (1 - value.ssim);
  return value;
}

double OpacitySparsityLoss(const std::vector<float>& opacity_logits,
                           std::size_t num_initial,
                           double weight,
                           std::vector<float>* dL_dlogits) {
  EOGS_CHECK(num_initial > 0);
  if (dL_dlogits) {
    EOGS_CHECK_EQ(dL_dlogits->size(), opacity_logits.size());
  }
  const std::size_t n = opacity_logits.size();
  const double scale = weight / static_cast<double>(num_initial);
  const auto sum = DeterministicSum<1>(n, 1 << 14, [&](std::size_t b, std::size_t e) {
    double acc = 0;
    for (std::size_t i = b; i < e; ++i) {
      const double s = 1.0 / (1.0 + std::exp(-static_cast<double>(opacity_logits[i])));
      acc += s;
      if (dL_dlogits) (*dL_dlogits)[i] += static_cast<float>(scale * s * (1 - s));
    }
    return std::array<double, 1>{acc};
  });
  return sum[0] / static_cast<double>(num_initial);
}

template <typename T>
double ShadowEntropyLoss(const util::Image<T>& shadow,
                         double weight,
                         util::Image<T>* dL_dshadow,
                         double clip_low,
                         double clip_high) {
  const std::size_t n = shadow.data().size();
  if (n == 0) return 0;
  if (dL_dshadow) CheckSameShape(shadow, *dL_dshadow);
  const T* l = shadow.data().data();
  T* g = dL_dshadow ? dL_dshadow->data().data() : nullptr;
  const double inv_ln2 = 1.0 / std::numbers::ln2;
  const double scale = weight / static_cast<double>(n);
  // Outside the clip c is a constant, so are its logarithms: most pixels (lit, l = 1) need no
  // log2 (same values as computing them per pixel).
  const double log_low = std::log2(clip_low), log_1m_low = std::log2(1 - clip_low);
  const double log_high = std::log2(clip_high), log_1m_high = std::log2(1 - clip_high);
  const auto sum = DeterministicSum<1>(n, 1 << 14, [&](std::size_t b, std::size_t e) {
    double acc = 0;
    for (std::size_t i = b; i < e; ++i) {
      const double li = l[i];
      const double c = std::clamp(li, clip_low, clip_high);
      const bool below = li<clip_low, above = li> clip_high;
      const double log_c = below ? log_low : (above ? log_high : std::log2(c));
      const double log_1mc = below ? log_1m_low : (above ? log_1m_high : std::log2(1 - c));
      const double term = li * log_c + (1 - li) * log_1mc;
      acc -= term;
      if (g) {
        double d = log_c - log_1mc;
        if (!below && !above) d += (li / c - (1 - li) / (1 - c)) * inv_ln2;
        g[i] += static_cast<T>(-scale * d);
      }
    }
    return std::array<double, 1>{acc};
  });
  return sum[0] / static_cast<double>(n);
}

#define EOGS_INSTANTIATE_LOSSES(T)                                                 \
  template double L1Loss<T>(                                                       \
      const util::Image<T>&, const util::Image<T>&, double, util::Image<T>*);      \
  template SsimTargetMoments<T> ComputeSsimTargetMoments<T>(const util::Image<T>&, \
                                                            const SsimOptions&);   \
  template double Ssim<T>(const util::Image<T>&,                                   \
                          const util::Image<T>&,                                   \
                          const SsimOptions&,                                      \
                          double,                                                  \
                          util::Image<T>*,                                         \
                          const SsimTargetMoments<T>*);                            \
  template PhotometricLossValue PhotometricLoss<T>(const util::Image<T>&,          \
                                                   const util::Image<T>&,          \
                                                   double,                         \
                                                   const SsimOptions&,             \
                                                   double,                         \
                                                   util::Image<T>*,                \
                                                   const SsimTargetMoments<T>*);   \
  template double ShadowEntropyLoss<T>(                                            \
      const util::Image<T>&, double, util::Image<T>*, double, double);
EOGS_INSTANTIATE_LOSSES(float)
EOGS_INSTANTIATE_LOSSES(double)
#undef EOGS_INSTANTIATE_LOSSES

}  // namespace eogs::train
