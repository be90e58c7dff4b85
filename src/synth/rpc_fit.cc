#include "synth/rpc_fit.h"

#include "util/error.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace eogs::synth {
namespace {

// Rounds to the RPC00B TRE's coefficient format (+d.ddddddE+d, i.e. 7 significant digits).
double RoundCoefficient(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6E", value);
  const double rounded = std::strtod(text, nullptr);
  return std::abs(rounded) < 1e-9 ? 0.0 : rounded;  // the TRE exponent has one digit
}

double RoundTo(double value, double step) { return std::round(value / step) * step; }
double CeilTo(double value, double step) { return std::max(step, std::ceil(value / step) * step); }

struct Sample {
  Eigen::Vector3d normalized;  // (L, P, H)
  Eigen::Vector2d pixel;       // (col, row)
};

std::vector<Sample> SampleGrid(const GeodeticProjection& project,
                               const GeodeticBox& box,
                               const camera::RpcCoefficients& rpc,
                               int nh,
                               int nv,
                               double stagger) {
  std::vector<Sample> samples;
  for (int k = 0; k < nv; ++k) {
    for (int j = 0; j < nh; ++j) {
      for (int i = 0; i < nh; ++i) {
        const double fi = (i + stagger) / (nh - 1), fj = (j + stagger) / (nh - 1);
        const double fk = (k + stagger) / (nv - 1);
        if (fi > 1 || fj > 1 || fk > 1) continue;
        const Eigen::Vector3d llh(box.min_lon_deg + fi * (box.max_lon_deg - box.min_lon_deg),
                                  box.min_lat_deg + fj * (box.max_lat_deg - box.min_lat_deg),
                                  box.min_height_m + fk * (box.max_height_m - box.min_height_m));
        samples.push_back({{(llh.x() - rpc.long_off) / rpc.long_scale,
                            (llh.y() - rpc.lat_off) / rpc.lat_scale,
                            (llh.z() - rpc.height_off) / rpc.height_scale},
                           project(llh)});
      }
    }
  }
  return samples;
}

// One image axis: num / den = target (normalised), den(0) = 1. Linearised as
// num.T - target * den'.T' = target, weighted by 1 / den of the previous pass (iterated).
void FitAxis(const std::vector<Sample>& samples,
             const std::vector<double>& target,
             double regularization,
             std::array<double, 20>* num,
             std::array<double, 20>* den) {
  const int n = static_cast<int>(samples.size());
  std::vector<double> weight(n, 1.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(39);
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::MatrixXd a(n + 39, 39);
    Eigen::VectorXd b(n + 39);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& q = samples[i].normalized;
      const Eigen::Matrix<double, 20, 1> t = RpcTerms(q.x(), q.y(), q.z());
      a.block<1, 20>(i, 0) = weight[i] * t.transpose();
      a.block<1, 19>(i, 20) = -weight[i] * target[i] * t.tail<19>().transpose();
      b(i) = weight[i] * target[i];
    }
    a.bottomRows(39) = std::sqrt(regularization) * Eigen::MatrixXd::Identity(39, 39);
    b.tail(39).setZero();
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    if (qr.rank() < 39)
      throw NumericError("synth: RPC fit is singular (rank " + std::to_string(qr.rank()) +
                         " of 39)");
    x = qr.solve(b);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& q = samples[i].normalized;
      const double d = 1.0 + RpcTerms(q.x(), q.y(), q.z()).tail<19>().dot(x.tail<19>());
      weight[i] = 1.0 / std::abs(d);
    }
  }
  for (int k = 0; k < 20; ++k) (*num)[k] = x(k);
  (*den)[0] = 1.0;
  for (int k = 1; k < 20; ++k) (*den)[k] = x(19 + k);
}

// RMS and max distance, px, between the RPC and the physical projection at the samples.
void Residuals(const std::vector<Sample>& samples,
               const camera::RpcModel& model,
               double* rms,
               double* max) {
  double sum = 0;
  *max = 0;
  const camera::RpcCoefficients& r = model.coefficients();
  for (const Sample& s : samples) {
    const Eigen::Vector3d llh(s.normalized.x() * r.long_scale + r.long_off,
                              s.normalized.y() * r.lat_scale + r.lat_off,
                              s.normalized.z() * r.height_scale + r.height_off);
    const double e = (model.Project(llh) - s.pixel).norm();
    sum += e * e;
    *max = std::max(*max, e);
  }
  *rms = std::sqrt(sum / std::max<std::size_t>(1, samples.size()));
}

}  // namespace

Eigen::Matrix<double, 20, 1> RpcTerms(double l, double p, double h) {
  Eigen::Matrix<double, 20, 1> t;
  t << 1, l, p, h, l * p, l * h, p * h, l * l, p * p, h * h, p * l * h, l * l * l, l * p * p,
      l * h * h, l * l * p, p * p * p, p * h * h, l * l * h, p * p * h, h * h * h;
  return t;
}

camera::RpcCoefficients FitRpc(const GeodeticProjection& project,
                               const GeodeticBox& box,
                               int width,
                               int height,
                               const RpcFitOptions& options,
                               RpcFitReport* report) {
  camera::RpcCoefficients rpc;
  // Normalisation in the TRE's resolution: integer pixels and metres, 1e-4 degrees.
  rpc.line_off = std::round(0.5 * (height - 1));
  rpc.samp_off = std::round(0.5 * (width - 1));
  rpc.line_scale = CeilTo(0.5 * height, 1.0);
  rpc.samp_scale = CeilTo(0.5 * width, 1.0);
  rpc.lat_off = RoundTo(0.5 * (box.min_lat_deg + box.max_lat_deg), 1e-4);
  rpc.long_off = RoundTo(0.5 * (box.min_lon_deg + box.max_lon_deg), 1e-4);
  rpc.lat_scale = CeilTo(0.5 * (box.max_lat_deg - box.min_lat_deg), 1e-4);
  rpc.long_scale = CeilTo(0.5 * (box.max_lon_deg - box.min_lon_deg), 1e-4);
  rpc.height_off = std::round(0.5 * (box.min_height_m + box.max_height_m));
  rpc.height_scale = CeilTo(0.5 * (box.max_height_m - box.min_height_m), 1.0);
  rpc.min_long = box.min_lon_deg;
  rpc.max_long = box.max_lon_deg;
  rpc.min_lat = box.min_lat_deg;
  rpc.max_lat = box.max_lat_deg;

  const std::vector<Sample> fit =
      SampleGrid(project, box, rpc, options.grid_horizontal, options.grid_vertical, 0.0);
  std::vector<double> rows(fit.size()), cols(fit.size());
  for (std::size_t i = 0; i < fit.size(); ++i) {
    rows[i] = (fit[i].pixel.y() - rpc.line_off) / rpc.line_scale;
    cols[i] = (fit[i].pixel.x() - rpc.samp_off) / rpc.samp_scale;
  }
  FitAxis(fit, rows, options.regularization, &rpc.line_num, &rpc.line_den);
  FitAxis(fit, cols, options.regularization, &rpc.samp_num, &rpc.samp_den);
  for (auto* c : {&rpc.line_num, &rpc.line_den, &rpc.samp_num, &rpc.samp_den})
    for (double& v : *c) v = RoundCoefficient(v);

  const camera::RpcModel model(rpc);
  // Independent check grid: staggered by half a step, so no point is a fit point.
  const std::vector<Sample> check =
      SampleGrid(project, box, rpc, options.grid_horizontal, options.grid_vertical, 0.5);
  if (report != nullptr) {
    Residuals(fit, model, &report->fit_rms_px, &report->fit_max_px);
    Residuals(check, model, &report->check_rms_px, &report->check_max_px);
    report->fit_points = static_cast<int>(fit.size());
    report->check_points = static_cast<int>(check.size());
  }
  return rpc;
}

}  // namespace eogs::synth
