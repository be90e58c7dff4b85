// The Gaussian scene model of METHOD §2.1 as a structure of arrays, its gradients, and the one
// place where the activations live: exp for scales, quaternion normalisation, sigmoid for
// opacity, and the SH-DC-to-colour map (colour = 0.5 + C0·f_dc, not clamped). Means are in the
// normalised UTM world frame (camera/affine_camera.h); features are SH DC coefficients.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <vector>

namespace eogs::splat {

// SH band-0 constant: colour = 0.5 + kShC0 · f_dc (METHOD §2.1).
inline constexpr double kShC0 = 0.28209479177387814;

// Trainable parameters of N Gaussians with d feature channels (d = 1 or 3).
struct GaussianModel {
  int feature_dim = 3;                // d
  std::vector<float> means;           // [N, 3] world units (normalised UTM)
  std::vector<float> log_scales;      // [N, 3] log of the standard deviations, world units
  std::vector<float> quats;           // [N, 4] (w, x, y, z), need not be normalised
  std::vector<float> opacity_logits;  // [N]
  std::vector<float> features;        // [N, d] SH DC coefficients f_dc

  std::size_t size() const { return opacity_logits.size(); }
  // Sets N and d; new entries are zero except quaternions, which become identity.
  void Resize(std::size_t n, int d);
  // Throws InternalError unless every array has the size implied by size() and feature_dim.
  void CheckShapes() const;
};

// dL/d(parameter) for every parameter of a GaussianModel, same layout.
struct GaussianGrads {
  int feature_dim = 3;
  std::vector<float> dL_dmeans;           // [N, 3]
  std::vector<float> dL_dlog_scales;      // [N, 3]
  std::vector<float> dL_dquats;           // [N, 4]
  std::vector<float> dL_dopacity_logits;  // [N]
  std::vector<float> dL_dfeatures;        // [N, d]

  // Zero gradients shaped like `model`.
  static GaussianGrads ZerosLike(const GaussianModel& model);
  std::size_t size() const { return dL_dopacity_logits.size(); }
  void SetZero();
};

// ---- Activations (the only definitions; rasterizer, reference and training use these) ----

inline double Sigmoid(double logit) { return 1.0 / (1.0 + std::exp(-logit)); }
// Inverse of Sigmoid, for initialisation (opacity in (0, 1)).
inline double Logit(double opacity) { return std::log(opacity / (1.0 - opacity)); }
inline double FeatureToColour(double f_dc) { return 0.5 + kShC0 * f_dc; }
inline double ColourToFeature(double colour) { return (colour - 0.5) / kShC0; }
// d colour / d f_dc.
inline constexpr double kColourPerFeature = kShC0;

// Rotation matrix of the normalised quaternion q / |q|, q = (w, x, y, z).
Eigen::Matrix3d RotationFromQuat(const Eigen::Vector4d& quat);

// World covariance Σ = R·S·Sᵀ·Rᵀ, S = diag(exp(log_scale)), R from the normalised quaternion.
Eigen::Matrix3d CovarianceFromScaleQuat(const Eigen::Vector3d& log_scale,
                                        const Eigen::Vector4d& quat);

// Backward of CovarianceFromScaleQuat: given dL/dΣ (treated as the gradient of a symmetric
// matrix function, i.e. both Σ_ij and Σ_ji entries carry their own share), returns
// dL/dlog_scale and dL/dquat (through the normalisation).
void CovarianceFromScaleQuatBackward(const Eigen::Vector3d& log_scale,
                                     const Eigen::Vector4d& quat,
                                     const Eigen::Matrix3d& dL_dcov,
                                     Eigen::Vector3d* dL_dlog_scale,
                                     Eigen::Vector4d* dL_dquat);

}  // namespace eogs::splat
