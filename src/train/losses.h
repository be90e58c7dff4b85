// Training losses of METHOD §4 with their backward passes. Images are planar util::Image<T>
// [C, H, W]. Every function returns the loss value and, when given a gradient buffer of the
// input's shape, ADDS weight · dLoss/dinput to it (so terms accumulate into one buffer).
// Instantiated for float (training) and double (finite-difference tests).
#pragma once

#include "util/image.h"

#include <cstdint>
#include <vector>

namespace eogs::train {

// Mean absolute difference over all channels and pixels (METHOD §4.1). The gradient at a zero
// difference is 0 (sign convention of torch.abs).
template <typename T>
double L1Loss(const util::Image<T>& pred,
              const util::Image<T>& target,
              double weight = 1.0,
              util::Image<T>* dL_dpred = nullptr);

struct SsimOptions {
  int window = 11;     // Gaussian window side, odd, pixels; zero padding of window/2
  double sigma = 1.5;  // Gaussian window standard deviation, pixels
  double c1 = 0.0001;  // (0.01)², stabiliser of the luminance term
  double c2 = 0.0009;  // (0.03)², stabiliser of the contrast-structure term
};

// The target's filtered moments μy and E[y²] per channel, [C, H, W] each: constant for a
// training view, so the trainer computes them once (2 of the 5 forward filters of Ssim).
template <typename T>
struct SsimTargetMoments {
  int window = 0;  // the SsimOptions they were filtered with
  double sigma = 0;
  util::Image<T> mean;         // μy
  util::Image<T> mean_square;  // E[y²]
};

template <typename T>
SsimTargetMoments<T> ComputeSsimTargetMoments(const util::Image<T>& target,
                                              const SsimOptions& options = {});

// Mean SSIM over all channels and pixels (Wang et al. 2004, Eq. 13), each channel filtered
// separately with the normalised Gaussian window and zero padding, as 3DGS's loss_utils.ssim.
// The gradient is taken w.r.t. `pred` only. `target_moments`, when given, must come from
// ComputeSsimTargetMoments(target, options) (the result is the same, faster).
template <typename T>
double Ssim(const util::Image<T>& pred,
            const util::Image<T>& target,
            const SsimOptions& options = {},
            double weight = 1.0,
            util::Image<T>* dSsim_dpred = nullptr,
            const SsimTargetMoments<T>* target_moments = nullptr);

struct PhotometricLossValue {
  double l1 = 0;
  double ssim = 0;
  double total = 0;  // (1 − λ)·L1 + λ·(1 − SSIM)
};

// L_photo = (1 − λ)·L1 + λ·(1 − SSIM) (METHOD §4.1, λ = lambda_dssim = 0.2).
template <typename T>
PhotometricLossValue PhotometricLoss(const util::Image<T>& pred,
                                     const util::Image<T>& target,
                                     double lambda_dssim,
                                     const SsimOptions& ssim_options = {},
                                     double weight = 1.0,
                                     util::Image<T>* dL_dpred = nullptr,
                                     const SsimTargetMoments<T>* target_moments = nullptr);

// Opacity sparsity (METHOD §4.3): Σ_k sigmoid(o_k) / num_initial. Gradient w.r.t. the logits
// o_k [N], added with `weight`.
double OpacitySparsityLoss(const std::vector<float>& opacity_logits,
                           std::size_t num_initial,
                           double weight = 1.0,
                           std::vector<float>* dL_dlogits = nullptr);

// Binary-shadow entropy (METHOD §4.3): −mean(l·log₂(c) + (1 − l)·log₂(1 − c)), c = clip(l, lo,
// hi) with lo = 0.05, hi = 0.95; the clip passes gradient inside [lo, hi] only (torch.clamp).
template <typename T>
double ShadowEntropyLoss(const util::Image<T>& shadow,
                         double weight = 1.0,
                         util::Image<T>* dL_dshadow = nullptr,
                         double clip_low = 0.05,
                         double clip_high = 0.95);

}  // namespace eogs::train
