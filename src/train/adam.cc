#include "train/adam.h"

#include "util/check.h"
#include "util/parallel.h"

#include <algorithm>
#include <cmath>

namespace eogs::train {

template <typename T>
void AdamState<T>::Step(const AdamHyper& hyper,
                        const std::vector<T>& grads,
                        std::vector<T>* params) {
  EOGS_CHECK_EQ(grads.size(), m_.size());
  EOGS_CHECK_EQ(params->size(), m_.size());
  ++step_;
  const double bc1 = 1.0 - std::pow(hyper.beta1, static_cast<double>(step_));
  const double bc2 = 1.0 - std::pow(hyper.beta2, static_cast<double>(step_));
  const T step_size = static_cast<T>(hyper.lr / bc1);
  const T inv_sqrt_bc2 = static_cast<T>(1.0 / std::sqrt(bc2));
  const T b1 = static_cast<T>(hyper.beta1), b2 = static_cast<T>(hyper.beta2);
  const T eps = static_cast<T>(hyper.eps);
  T* p = params->data();
  const T* g = grads.data();
  util::ParallelFor(m_.size(), 1 << 15, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      m_[i] = b1 * m_[i] + (T(1) - b1) * g[i];
      v_[i] = b2 * v_[i] + (T(1) - b2) * g[i] * g[i];
      p[i] -= step_size * m_[i] / (std::sqrt(v_[i]) * inv_sqrt_bc2 + eps);
    }
  });
}

template <typename T>
void CompactRows(const std::vector<std::uint8_t>& keep, int stride, std::vector<T>* values) {
  EOGS_CHECK_EQ(values->size(), keep.size() * static_cast<std::size_t>(stride));
  std::size_t out = 0;
  for (std::size_t r = 0; r < keep.size(); ++r) {
    if (!keep[r]) continue;
    for (int k = 0; k < stride; ++k) (*values)[out * stride + k] = (*values)[r * stride + k];
    ++out;
  }
  values->resize(out * stride);
}

template <typename T>
void AdamState<T>::Compact(const std::vector<std::uint8_t>& keep, int stride) {
  CompactRows(keep, stride, &m_);
  CompactRows(keep, stride, &v_);
}

template <typename T>
void AdamState<T>::ZeroMoments() {
  std::fill(m_.begin(), m_.end(), T(0));
  std::fill(v_.begin(), v_.end(), T(0));
}

template <typename T>
void AdamState<T>::Restore(std::vector<T> m, std::vector<T> v, std::int64_t step) {
  EOGS_CHECK_EQ(m.size(), v.size());
  m_ = std::move(m);
  v_ = std::move(v);
  step_ = step;
}

template class AdamState<float>;
template class AdamState<double>;
template void CompactRows<float>(const std::vector<std::uint8_t>&, int, std::vector<float>*);
template void CompactRows<double>(const std::vector<std::uint8_t>&, int, std::vector<double>*);
template void CompactRows<std::uint8_t>(const std::vector<std::uint8_t>&,
                                        int,
                                        std::vector<std::uint8_t>*);

}  // namespace eogs::train
