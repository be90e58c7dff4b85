#include "splat/gaussian_model.h"

#include "util/check.h"

#include <algorithm>

namespace eogs::splat {

void GaussianModel::Resize(std::size_t n, int d) {
  EOGS_CHECK(d >= 1) << "feature_dim=" << d;
  const std::size_t old_n = size();
  feature_dim = d;
  means.resize(3 * n, 0.0f);
  log_scales.resize(3 * n, 0.0f);
  quats.resize(4 * n, 0.0f);
  for (std::size_t i = old_n; i < n; ++i) quats[4 * i] = 1.0f;
  opacity_logits.resize(n, 0.0f);
  features.resize(static_cast<std::size_t>(d) * n, 0.0f);
}

void GaussianModel::CheckShapes() const {
  const std::size_t n = size();
  EOGS_CHECK(feature_dim >= 1) << "feature_dim=" << feature_dim;
  EOGS_CHECK_EQ(means.size(), 3 * n);
  EOGS_CHECK_EQ(log_scales.size(), 3 * n);
  EOGS_CHECK_EQ(quats.size(), 4 * n);
  EOGS_CHECK_EQ(features.size(), static_cast<std::size_t>(feature_dim) * n);
}

GaussianGrads GaussianGrads::ZerosLike(const GaussianModel& model) {
  const std::size_t n = model.size();
  GaussianGrads g;
  g.feature_dim = model.feature_dim;
  g.dL_dmeans.assign(3 * n, 0.0f);
  g.dL_dlog_scales.assign(3 * n, 0.0f);
  g.dL_dquats.assign(4 * n, 0.0f);
  g.dL_dopacity_logits.assign(n, 0.0f);
  g.dL_dfeatures.assign(static_cast<std::size_t>(model.feature_dim) * n, 0.0f);
  return g;
}

void GaussianGrads::SetZero() {
  for (auto* v : {&dL_dmeans, &dL_dlog_scales, &dL_dquats, &dL_dopacity_logits, &dL_dfeatures}) {
    std::fill(v->begin(), v->end(), 0.0f);
  }
}

namespace {

// R(q) for a unit quaternion q = (w, x, y, z).
Eigen::Matrix3d RotationFromUnitQuat(const Eigen::Vector4d& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d r;
  r << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return r;
}

}  // namespace

Eigen::Matrix3d RotationFromQuat(const Eigen::Vector4d& quat) {
  const double norm = quat.norm();
  EOGS_CHECK(norm > 0.0) << "zero quaternion";
  return RotationFromUnitQuat(quat / norm);
}

Eigen::Matrix3d CovarianceFromScaleQuat(const Eigen::Vector3d& log_scale,
                                        const Eigen::Vector4d& quat) {
  const Eigen::Matrix3d m = RotationFromQuat(quat) * log_scale.array().exp().matrix().asDiagonal();
  return m * m.transpose();
}

void CovarianceFromScaleQuatBackward(const Eigen::Vector3d& log_scale,
                                     const Eigen::Vector4d& quat,
                                     const Eigen::Matrix3d& dL_dcov,
                                     Eigen::Vector3d* dL_dlog_scale,
                                     Eigen::Vector4d* dL_dquat) {
  const double norm = quat.norm();
  const Eigen::Vector4d q = quat / norm;
  const Eigen::Matrix3d r = RotationFromUnitQuat(q);
  const Eigen::Vector3d s = log_scale.array().exp();
  const Eigen::Matrix3d m = r * s.asDiagonal();
  // Σ = M·Mᵀ  =>  dL/dM = (G + Gᵀ)·M for G = dL/dΣ.
  const Eigen::Matrix3d dL_dm = (dL_dcov + dL_dcov.transpose()) * m;
  // M = R·diag(s): dL/ds_i = Σ_j dL/dM_ji R_ji, dL/dR_ji = dL/dM_ji s_i.
  for (int i = 0; i < 3; ++i) (*dL_dlog_scale)[i] = dL_dm.col(i).dot(r.col(i)) * s[i];
  const Eigen::Matrix3d g = dL_dm * s.asDiagonal();  // dL/dR
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Vector4d dL_dq;
  dL_dq[0] =
      2 * (-z * g(0, 1) + y * g(0, 2) + z * g(1, 0) - x * g(1, 2) - y * g(2, 0) + x * g(2, 1));
  dL_dq[1] = 2 * (y * g(0, 1) + z * g(0, 2) + y * g(1, 0) - 2 * x * g(1, 1) - w * g(1, 2) +
                  z * g(2, 0) + w * g(2, 1) - 2 * x * g(2, 2));
  dL_dq[2] = 2 * (-2 * y * g(0, 0) + x * g(0, 1) + w * g(0, 2) + x * g(1, 0) + z * g(1, 2) -
                  w * g(2, 0) + z * g(2, 1) - 2 * y * g(2, 2));
  dL_dq[3] = 2 * (-2 * z * g(0, 0) - w * g(0, 1) + x * g(0, 2) + w * g(1, 0) - 2 * z * g(1, 1) +
                  y * g(1, 2) + x * g(2, 0) + y * g(2, 1));
  // Through q = quat / |quat|.
  *dL_dquat = (dL_dq - q * q.dot(dL_dq)) / norm;
}

}  // namespace eogs::splat
