#include "camera/rpc_model.h"

#include "util/error.h"

#include <Eigen/LU>

#include <cmath>
#include <sstream>

namespace eogs::camera {
namespace {

using Terms = std::array<double, 20>;

// The 20 RPC00B monomials of normalised (L, P, H) and their partial derivatives.
struct MonomialBasis {
  Terms value, d_l, d_p, d_h;
};

void EvaluateBasis(double l, double p, double h, bool with_derivatives, MonomialBasis* basis) {
  basis->value = {1.0,       l,         p,         h,         l * p,     l * h,     p * h,
                  l * l,     p * p,     h * h,     p * l * h, l * l * l, l * p * p, l * h * h,
                  l * l * p, p * p * p, p * h * h, l * l * h, p * p * h, h * h * h};
  if (!with_derivatives) return;
  basis->d_l = {0.0,   1.0,         0.0,   0.0,   p,           h,   0.0, 2.0 * l,     0.0, 0.0,
                p * h, 3.0 * l * l, p * p, h * h, 2.0 * l * p, 0.0, 0.0, 2.0 * l * h, 0.0, 0.0};
  basis->d_p = {0.0,   0.0, 1.0,         0.0, l,     0.0,         h,     0.0, 2.0 * p,     0.0,
                l * h, 0.0, 2.0 * l * p, 0.0, l * l, 3.0 * p * p, h * h, 0.0, 2.0 * p * h, 0.0};
  basis->d_h = {0.0,   0.0, 0.0, 1.0,         0.0, l,   p,           0.0,   0.0,   2.0 * h,
                p * l, 0.0, 0.0, 2.0 * l * h, 0.0, 0.0, 2.0 * p * h, l * l, p * p, 3.0 * h * h};
}

double Dot(const std::array<double, 20>& coefficients, const Terms& terms) {
  double sum = 0.0;
  for (int k = 0; k < 20; ++k) sum += coefficients[k] * terms[k];
  return sum;
}

// One rational polynomial num/den and, optionally, its gradient w.r.t. (L, P, H).
double EvaluateRatio(const std::array<double, 20>& num,
                     const std::array<double, 20>& den,
                     const MonomialBasis& basis,
                     Eigen::Vector3d* gradient_lph) {
  const double n = Dot(num, basis.value);
  const double d = Dot(den, basis.value);
  if (gradient_lph != nullptr) {
    const double inv_d2 = 1.0 / (d * d);
    (*gradient_lph)(0) = (Dot(num, basis.d_l) * d - n * Dot(den, basis.d_l)) * inv_d2;
    (*gradient_lph)(1) = (Dot(num, basis.d_p) * d - n * Dot(den, basis.d_p)) * inv_d2;
    (*gradient_lph)(2) = (Dot(num, basis.d_h) * d - n * Dot(den, basis.d_h)) * inv_d2;
  }
  return n / d;
}

std::string FormatValue(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

}  // namespace

std::string ValidateRpc(const RpcCoefficients& rpc) {
  const std::pair<const char*, double> offsets[] = {{"LINE_OFF", rpc.line_off},
                                                    {"SAMP_OFF", rpc.samp_off},
                                                    {"LAT_OFF", rpc.lat_off},
                                                    {"LONG_OFF", rpc.long_off},
                                                    {"HEIGHT_OFF", rpc.height_off}};
  for (const auto& [name, value] : offsets) {
    if (!std::isfinite(value)) {
      return std::string(name) + "=" + FormatValue(value) + " (expected a finite number)";
    }
  }
  const std::pair<const char*, double> scales[] = {{"LINE_SCALE", rpc.line_scale},
                                                   {"SAMP_SCALE", rpc.samp_scale},
                                                   {"LAT_SCALE", rpc.lat_scale},
                                                   {"LONG_SCALE", rpc.long_scale},
                                                   {"HEIGHT_SCALE", rpc.height_scale}};
  for (const auto& [name, value] : scales) {
    if (!std::isfinite(value) || value == 0.0) {
      return std::string(name) + "=" + FormatValue(value) + " (expected a finite non-zero scale)";
    }
  }
  const std::pair<const char*, const std::array<double, 20>*> lists[] = {
      {"LINE_NUM_COEFF", &rpc.line_num},
      {"LINE_DEN_COEFF", &rpc.line_den},
      {"SAMP_NUM_COEFF", &rpc.samp_num},
      {"SAMP_DEN_COEFF", &rpc.samp_den}};
  for (const auto& [name, list] : lists) {
    for (int k = 0; k < 20; ++k) {
      if (!std::isfinite((*list)[k])) {
        return std::string(name) + "_" + std::to_string(k + 1) + "=" + FormatValue((*list)[k]) +
               " (expected a finite number)";
      }
    }
  }
  for (const auto& [name, list] : {lists[1], lists[3]}) {
    bool all_zero = true;
    for (double c : *list) all_zero = all_zero && c == 0.0;
    if (all_zero) return std::string(name) + "=0 (expected a non-zero denominator polynomial)";
  }
  return "";
}

RpcModel::RpcModel(const RpcCoefficients& coefficients) : rpc_(coefficients) {
  const std::string problem = ValidateRpc(rpc_);
  if (!problem.empty()) throw InputError("camera: invalid RPC coefficient " + problem);
}

Eigen::Vector2d RpcModel::Project(const Eigen::Vector3d& lon_lat_h) const {
  return ProjectWithJacobian(lon_lat_h, nullptr);
}

Eigen::Matrix<double, 2, 3> RpcModel::ProjectJacobian(const Eigen::Vector3d& lon_lat_h) const {
  Eigen::Matrix<double, 2, 3> jacobian;
  ProjectWithJacobian(lon_lat_h, &jacobian);
  return jacobian;
}

Eigen::Vector2d RpcModel::ProjectWithJacobian(const Eigen::Vector3d& lon_lat_h,
                                              Eigen::Matrix<double, 2, 3>* jacobian) const {
  const double l = (lon_lat_h(0) - rpc_.long_off) / rpc_.long_scale;
  const double p = (lon_lat_h(1) - rpc_.lat_off) / rpc_.lat_scale;
  const double h = (lon_lat_h(2) - rpc_.height_off) / rpc_.height_scale;
  MonomialBasis basis;
  EvaluateBasis(l, p, h, jacobian != nullptr, &basis);
  Eigen::Vector3d d_col_d_lph, d_row_d_lph;
  const bool with_gradient = jacobian != nullptr;
  const double col_normalized =
      EvaluateRatio(rpc_.samp_num, rpc_.samp_den, basis, with_gradient ? &d_col_d_lph : nullptr);
  const double row_normalized =
      EvaluateRatio(rpc_.line_num, rpc_.line_den, basis, with_gradient ? &d_row_d_lph : nullptr);
  if (with_gradient) {
    // Chain rule through the normalisations: d(col)/d(lon) = SAMP_SCALE / LONG_SCALE · dS/dL.
    const Eigen::Vector3d inv_input_scale(
        1.0 / rpc_.long_scale, 1.0 / rpc_.lat_scale, 1.0 / rpc_.height_scale);
    jacobian->row(0) = rpc_.samp_scale * d_col_d_lph.cwiseProduct(inv_input_scale).transpose();
    jacobian->row(1) = rpc_.line_scale * d_row_d_lph.cwiseProduct(inv_input_scale).transpose();
  }
  return {col_normalized * rpc_.samp_scale + rpc_.samp_off,
          row_normalized * rpc_.line_scale + rpc_.line_off};
}

Eigen::Vector2d RpcModel::Localize(const Eigen::Vector2d& col_row, double h_m) const {
  return Localize(col_row, h_m, Eigen::Vector2d(rpc_.long_off, rpc_.lat_off));
}

Eigen::Vector2d RpcModel::Localize(const Eigen::Vector2d& col_row,
                                   double h_m,
                                   const Eigen::Vector2d& lon_lat_start_deg) const {
  // Newton on f(lon, lat) = Project(lon, lat, h) - col_row with the analytic 2x2 Jacobian; a step
  // that increases the error is halved (the RPC is close to affine, so this rarely triggers).
  Eigen::Vector3d x(lon_lat_start_deg(0), lon_lat_start_deg(1), h_m);
  Eigen::Matrix<double, 2, 3> jacobian;
  Eigen::Vector2d residual = ProjectWithJacobian(x, &jacobian) - col_row;
  double error = residual.norm();
  for (int iteration = 0; iteration < kLocalizeMaxIterations; ++iteration) {
    if (error < kLocalizeTolerancePx) return x.head<2>();
    const Eigen::Matrix2d j2 = jacobian.leftCols<2>();
    const double det = j2.determinant();
    if (!std::isfinite(det) || det == 0.0) break;
    Eigen::Vector2d step = -j2.inverse() * residual;
    for (int halving = 0; halving < 30; ++halving) {
      Eigen::Vector3d candidate = x;
      candidate.head<2>() += step;
      Eigen::Matrix<double, 2, 3> candidate_jacobian;
      const Eigen::Vector2d candidate_residual =
          ProjectWithJacobian(candidate, &candidate_jacobian) - col_row;
      const double candidate_error = candidate_residual.norm();
      if (candidate_error < error || halving == 29) {
        x = candidate;
        jacobian = candidate_jacobian;
        residual = candidate_residual;
        error = candidate_error;
        break;
      }
      step *= 0.5;
    }
    if (!std::isfinite(error)) break;
  }
  if (error < kLocalizeTolerancePx) return x.head<2>();
  std::ostringstream message;
  message << "camera: RPC localisation did not converge to " << kLocalizeTolerancePx
          << " px; the pixel may lie outside the RPC's domain (col=" << col_row(0)
          << ", row=" << col_row(1) << ", h_m=" << h_m << ", residual_px=" << error << ")";
  throw NumericError(message.str());
}

}  // namespace eogs::camera
