#include "match/pointing_correction.h"

#include "camera/triangulation.h"
#include "util/check.h"
#include "util/error.h"
#include "util/parallel.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace eogs::match {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double MedianOf(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const std::size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

// d(lon_deg, lat_deg, h_m) / d(east_m, north_m, up_m) near `lon_lat_h`: conditions the solves.
Eigen::Vector3d DegreesPerMetre(const Eigen::Vector3d& lon_lat_h) {
  constexpr double kMetresPerDegree = 111320.0;
  return {1.0 / (kMetresPerDegree * std::cos(lon_lat_h.y() * M_PI / 180.0)),
          1.0 / kMetresPerDegree,
          1.0};
}

// Solves S·x = g for a small symmetric positive definite S by Cholesky, written out because
// GCC 12 with -march=native reports a false maybe-uninitialized inside Eigen's dynamic-size
// AVX-512 LDLT/LLT kernels (an error with -Werror).
// `s` is [n, n] row-major, `g` [n]; returns x [n].
std::vector<double> SolveSymmetricPositive(const std::vector<double>& s, std::vector<double> x) {
  const auto n = static_cast<Eigen::Index>(x.size());
  std::vector<double> l(static_cast<std::size_t>(n * n), 0.0);  // [n, n] lower factor, row-major
  const auto at = [&l, n](Eigen::Index i, Eigen::Index j) -> double& {
    return l[static_cast<std::size_t>(i * n + j)];
  };
  for (Eigen::Index j = 0; j < n; ++j) {
    double diagonal = s[static_cast<std::size_t>(j * n + j)];
    for (Eigen::Index k = 0; k < j; ++k) diagonal -= at(j, k) * at(j, k);
    if (!(diagonal > 0)) throw NumericError("match: pointing-correction system is not positive");
    at(j, j) = std::sqrt(diagonal);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double value = s[static_cast<std::size_t>(i * n + j)];
      for (Eigen::Index k = 0; k < j; ++k) value -= at(i, k) * at(j, k);
      at(i, j) = value / at(j, j);
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {  // L·y = g
    for (Eigen::Index k = 0; k < i; ++k) x[i] -= at(i, k) * x[k];
    x[i] /= at(i, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // Lᵀ·x = y
    for (Eigen::Index k = i + 1; k < n; ++k) x[i] -= at(k, i) * x[k];
    x[i] /= at(i, i);
  }
  return x;
}

// Minimum-norm gauge (see the header): shifts_px[v] += J_v·ΔX, ΔX = argmin Σ |shift_v + J_v·ΔX|²
// over the estimated views. J_v in pixels per metre (east, north, up) at `center`.
void RemoveCommonTranslation(const std::vector<const camera::RpcModel*>& rpcs,
                             const Eigen::Vector3d& center_lon_lat_h,
                             const std::vector<bool>& estimated,
                             std::vector<Eigen::Vector2d>* shifts_px) {
  const Eigen::Vector3d degrees_per_metre = DegreesPerMetre(center_lon_lat_h);
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  std::vector<Eigen::Matrix<double, 2, 3>> jacobians(rpcs.size());
  for (std::size_t v = 0; v < rpcs.size(); ++v) {
    if (!estimated[v]) continue;
    jacobians[v] = rpcs[v]->ProjectJacobian(center_lon_lat_h) * degrees_per_metre.asDiagonal();
    normal += jacobians[v].transpose() * jacobians[v];
    rhs -= jacobians[v].transpose() * (*shifts_px)[v];
  }
  const Eigen::LDLT<Eigen::Matrix3d> solver(normal);
  if (solver.info() != Eigen::Success || !(normal.determinant() > 0)) return;
  const Eigen::Vector3d translation_m = solver.solve(rhs);
  for (std::size_t v = 0; v < rpcs.size(); ++v) {
    if (estimated[v]) (*shifts_px)[v] += jacobians[v] * translation_m;
  }
}

}  // namespace

void TrackTriangulationOptions::Check() const {
  if (!(inlier_px > 0)) {
    throw ConfigError("match: 'pointing.inlier_px' must be > 0, got " + std::to_string(inlier_px));
  }
  if (min_views < 2) {
    throw ConfigError("match: 'pointing.min_views' must be >= 2, got " + std::to_string(min_views));
  }
}

void PointingCorrectionOptions::Check() const {
  triangulation.Check();
  if (max_iterations < 1) {
    throw ConfigError("match: 'pointing.max_iterations' must be >= 1, got " +
                      std::to_string(max_iterations));
  }
  if (!(tolerance_px > 0)) {
    throw ConfigError("match: 'pointing.tolerance_px' must be > 0, got " +
                      std::to_string(tolerance_px));
  }
  if (min_observations < 1) {
    throw ConfigError("match: 'pointing.min_observations' must be >= 1, got " +
                      std::to_string(min_observations));
  }
}

TriangulatedTracks TriangulateTracks(const std::vector<const camera::RpcModel*>& rpcs,
                                     const TiePoints& tie_points,
                                     const std::vector<Eigen::Vector2d>& shifts_px,
                                     const TrackTriangulationOptions& options) {
  options.Check();
  EOGS_CHECK_EQ(rpcs.size(), tie_points.features.size());
  EOGS_CHECK(shifts_px.empty() || shifts_px.size() == rpcs.size());
  const std::size_t num_tracks = tie_points.tracks.size();
  TriangulatedTracks result;
  result.lon_lat_h.assign(num_tracks, Eigen::Vector3d::Constant(kNaN));
  result.rms_px.assign(num_tracks, kNaN);
  result.inlier.resize(num_tracks);
  util::ParallelFor(num_tracks, 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t) {
      const Track& track = tie_points.tracks[t];
      std::vector<bool>& inlier = result.inlier[t];
      inlier.assign(track.size(), true);
      // Two passes: all observations, then without those beyond the inlier limit.
      for (int pass = 0; pass < 2; ++pass) {
        std::vector<camera::TiePointObservation> observations;
        std::vector<std::size_t> used;
        for (std::size_t i = 0; i < track.size(); ++i) {
          if (!inlier[i]) continue;
          const int view = track[i].view;
          Eigen::Vector2d col_row = tie_points.Position(track[i]);
          if (!shifts_px.empty()) col_row -= shifts_px[view];
          observations.push_back({rpcs[view], col_row});
          used.push_back(i);
        }
        if (static_cast<int>(observations.size()) < options.min_views) break;
        camera::TriangulationOptions triangulation;
        triangulation.start_height_m = rpcs[track[used[0]].view]->coefficients().height_off;
        const camera::TriangulatedPoint point = camera::TriangulateRpc(observations, triangulation);
        if (!point.converged) break;
        // Outside an RPC's height domain the rational polynomials extrapolate: such a point is a
        // wrong match slid along the epipolar curve, not a surface point (see the header).
        const bool inside_domain = std::all_of(used.begin(), used.end(), [&](std::size_t k) {
          const camera::RpcCoefficients& rpc = rpcs[track[k].view]->coefficients();
          return std::abs(point.lon_lat_h.z() - rpc.height_off) <= std::abs(rpc.height_scale);
        });
        if (!inside_domain) break;
        bool all_inliers = true;
        double sum_squares = 0;
        for (std::size_t k = 0; k < used.size(); ++k) {
          const double norm = point.residuals_px[k].norm();
          sum_squares += norm * norm;
          if (norm > options.inlier_px) {
            inlier[used[k]] = false;
            all_inliers = false;
          }
        }
        if (all_inliers) {
          result.lon_lat_h[t] = point.lon_lat_h;
          result.rms_px[t] = std::sqrt(sum_squares / used.size());
          break;
        }
      }
      if (!result.lon_lat_h[t].allFinite()) inlier.assign(track.size(), false);
    }
  });
  for (std::size_t t = 0; t < num_tracks; ++t) result.num_valid += result.valid(t) ? 1 : 0;
  return result;
}

PointingCorrectionReport EstimatePointingCorrection(
    const std::vector<const camera::RpcModel*>& rpcs,
    const TiePoints& tie_points,
    const PointingCorrectionOptions& options) {
  options.Check();
  const std::size_t num_views = rpcs.size();
  EOGS_CHECK_EQ(num_views, tie_points.features.size());
  std::vector<Eigen::Vector2d> shifts_px(num_views, Eigen::Vector2d::Zero());
  std::vector<bool> estimated(num_views, false);
  PointingCorrectionReport report;
  // While the shifts are unknown the residuals carry the pointing errors (tens of pixels), so
  // the inlier limit starts open and closes to options.triangulation.inlier_px as the robust
  // spread of the residuals (3·1.4826·MAD) shrinks.
  TrackTriangulationOptions triangulation = options.triangulation;
  triangulation.inlier_px = std::numeric_limits<double>::max();
  const auto rms_of_inliers = [&](const TriangulatedTracks& tracks,
                                  const std::vector<Eigen::Vector2d>& shifts,
                                  std::vector<double>* norms) {
    double sum_squares = 0;
    int count = 0;
    for (std::size_t t = 0; t < tracks.lon_lat_h.size(); ++t) {
      if (!tracks.valid(t)) continue;
      const Track& track = tie_points.tracks[t];
      for (std::size_t i = 0; i < track.size(); ++i) {
        if (!tracks.inlier[t][i]) continue;
        const int view = track[i].view;
        const Eigen::Vector2d residual =
            rpcs[view]->Project(tracks.lon_lat_h[t]) + shifts[view] - tie_points.Position(track[i]);
        sum_squares += residual.squaredNorm();
        ++count;
        if (norms != nullptr) norms->push_back(residual.norm());
      }
    }
    return count > 0 ? std::sqrt(sum_squares / count) : 0.0;
  };

  TriangulatedTracks tracks;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    tracks = TriangulateTracks(rpcs, tie_points, shifts_px, triangulation);
    std::vector<double> norms;
    const double rms = rms_of_inliers(tracks, shifts_px, &norms);
    if (iteration == 0) report.rms_before_px = rms;
    const double previous_limit = triangulation.inlier_px;
    triangulation.inlier_px =
        std::max(options.triangulation.inlier_px, 3.0 * 1.4826 * MedianOf(norms));

    // One Gauss-Newton step on all shifts jointly, the track points eliminated (Schur
    // complement): residual r = observed - (RPC_v(X) + shift_v) ≈ J_X·δX + δshift_v.
    std::vector<int> counts(num_views, 0);
    for (std::size_t t = 0; t < tracks.lon_lat_h.size(); ++t) {
      if (!tracks.valid(t)) continue;
      for (std::size_t i = 0; i < tie_points.tracks[t].size(); ++i) {
        if (tracks.inlier[t][i]) ++counts[tie_points.tracks[t][i].view];
      }
    }
    std::vector<int> unknown(num_views, -1);  // view -> index of its shift in the system
    int num_unknowns = 0;
    for (std::size_t v = 0; v < num_views; ++v) {
      estimated[v] = counts[v] >= options.min_observations;
      if (estimated[v]) unknown[v] = num_unknowns++;
    }
    if (num_unknowns == 0) break;
    const auto size = static_cast<std::size_t>(2 * num_unknowns);
    std::vector<double> schur(size * size, 0.0);  // [2U, 2U] row-major
    std::vector<double> gradient(size, 0.0);      // [2U]
    const auto add_block = [&schur, size](int row, int col, const Eigen::Matrix2d& block) {
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 2; ++c) schur[(row + r) * size + col + c] += block(r, c);
      }
    };
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    int num_points = 0;
    for (std::size_t t = 0; t < tracks.lon_lat_h.size(); ++t) {
      if (!tracks.valid(t)) continue;
      const Track& track = tie_points.tracks[t];
      const Eigen::Vector3d& x = tracks.lon_lat_h[t];
      center += x;
      ++num_points;
      const Eigen::Vector3d metres_scale = DegreesPerMetre(x);
      Eigen::Matrix3d h_xx = Eigen::Matrix3d::Zero();
      Eigen::Vector3d b_x = Eigen::Vector3d::Zero();
      std::vector<std::pair<int, Eigen::Matrix<double, 3, 2>>> h_xt;  // per observation
      std::vector<std::pair<int, Eigen::Vector2d>> b_t;
      for (std::size_t i = 0; i < track.size(); ++i) {
        const int view = track[i].view;
        if (!tracks.inlier[t][i] || unknown[view] < 0) continue;
        Eigen::Matrix<double, 2, 3> jacobian;
        const Eigen::Vector2d projected = rpcs[view]->ProjectWithJacobian(x, &jacobian);
        jacobian = jacobian * metres_scale.asDiagonal();
        const Eigen::Vector2d residual =
            tie_points.Position(track[i]) - (projected + shifts_px[view]);
        h_xx += jacobian.transpose() * jacobian;
        b_x += jacobian.transpose() * residual;
        h_xt.push_back({unknown[view], jacobian.transpose()});
        b_t.push_back({unknown[view], residual});
      }
      if (h_xt.size() < 2) continue;
      // Closed-form 3x3 inverse (a matrix right-hand side in LDLT::solve trips GCC 12's false
      // maybe-uninitialized in Eigen's AVX-512 kernels).
      const Eigen::Matrix3d h_xx_inverse = h_xx.inverse();
      const Eigen::Vector3d h_xx_inv_b = h_xx_inverse * b_x;
      for (std::size_t i = 0; i < h_xt.size(); ++i) {
        const int row = 2 * h_xt[i].first;
        add_block(row, row, Eigen::Matrix2d::Identity());
        const Eigen::Vector2d g = b_t[i].second - h_xt[i].second.transpose() * h_xx_inv_b;
        gradient[row] += g.x();
        gradient[row + 1] += g.y();
        const Eigen::Matrix<double, 3, 2> h_xx_inv_h = h_xx_inverse * h_xt[i].second;
        for (std::size_t k = 0; k < h_xt.size(); ++k) {
          const int col = 2 * h_xt[k].first;
          add_block(col, row, -h_xt[k].second.transpose() * h_xx_inv_h);
        }
      }
    }
    if (num_points == 0) break;
    center /= num_points;
    // The system is singular along the common scene translation (3 dof), and nearly singular
    // along the translation of a group of views that shares few tracks with the rest (or the
    // along-epipolar shift of a two-view group), where round-off in the gradient then gave
    // steps of thousands of pixels (synthetic 128 m scene, seed 3: 70 tracks over 8 views). A
    // ridge of kStepRidge (each inlier observation adds 1 to its view's diagonal) damps those
    // directions to a near minimum-norm step and costs nothing elsewhere: it only slows the
    // Gauss-Newton step, the fixed point is unchanged. RemoveCommonTranslation then fixes the
    // gauge exactly.
    constexpr double kStepRidge = 0.01;
    double max_diagonal = 0;
    for (std::size_t k = 0; k < size; ++k)
      max_diagonal = std::max(max_diagonal, schur[k * size + k]);
    for (std::size_t k = 0; k < size; ++k)
      schur[k * size + k] += std::max(kStepRidge, 1e-9 * max_diagonal);
    const std::vector<double> step = SolveSymmetricPositive(schur, gradient);
    std::vector<Eigen::Vector2d> updated(num_views, Eigen::Vector2d::Zero());
    for (std::size_t v = 0; v < num_views; ++v) {
      if (estimated[v]) {
        updated[v] = shifts_px[v] + Eigen::Vector2d(step[2 * unknown[v]], step[2 * unknown[v] + 1]);
      }
    }
    RemoveCommonTranslation(rpcs, center, estimated, &updated);
    double max_change = 0;
    for (std::size_t v = 0; v < num_views; ++v) {
      max_change = std::max(max_change, (updated[v] - shifts_px[v]).norm());
    }
    shifts_px = updated;
    report.iterations = iteration + 1;
    // Converged once the shifts settle AND the inlier limit has closed to its final value.
    if (max_change < options.tolerance_px && triangulation.inlier_px <= previous_limit &&
        triangulation.inlier_px <= options.triangulation.inlier_px) {
      report.converged = true;
      break;
    }
  }
  tracks = TriangulateTracks(rpcs, tie_points, shifts_px, triangulation);
  report.rms_after_px = rms_of_inliers(tracks, shifts_px, nullptr);

  report.views.resize(num_views);
  std::vector<double> sum_squares(num_views, 0.0);
  for (std::size_t t = 0; t < tracks.lon_lat_h.size(); ++t) {
    if (!tracks.valid(t)) continue;
    const Track& track = tie_points.tracks[t];
    for (std::size_t i = 0; i < track.size(); ++i) {
      if (!tracks.inlier[t][i]) continue;
      const int view = track[i].view;
      sum_squares[view] += (rpcs[view]->Project(tracks.lon_lat_h[t]) + shifts_px[view] -
                            tie_points.Position(track[i]))
                               .squaredNorm();
      ++report.views[view].num_tie_points;
    }
  }
  for (std::size_t v = 0; v < num_views; ++v) {
    ViewPointingCorrection& view = report.views[v];
    view.estimated = estimated[v];
    view.shift_px = shifts_px[v];
    view.residual_rms_px =
        view.num_tie_points > 0 ? std::sqrt(sum_squares[v] / view.num_tie_points) : 0.0;
  }
  report.tracks = std::move(tracks);
  return report;
}

}  // namespace eogs::match
