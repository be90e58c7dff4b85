// Random initialisation of the Gaussians in the scene box (METHOD §2.2; no SfM points):
// N = floor(ρ·8·s³) points uniform in [−1, 1]³ (world units), kept when strictly inside
// (m·min_world, m·max_world); colour c in every channel (f_dc = (c − 0.5)/C0), isotropic scale
// sqrt(mean squared distance to the k nearest neighbours) (clamped at 1e-7 on the square),
// identity rotation, opacity α₀ (logit log(α₀/(1 − α₀))).
#pragma once

#include "splat/gaussian_model.h"
#include "train/rng.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace eogs::train {

struct InitializationOptions {
  double density_per_m3 = 0.13;  // ρ
  double box_margin = 1.1;       // m, a scaling about the world origin
  double colour = 1.1;
  double opacity = 0.01;
  int knn = 3;
  int feature_dim = 3;  // d
};

struct InitializationResult {
  splat::GaussianModel model;
  std::int64_t num_drawn = 0;   // ρ·8·s³
  double spatial_lr_scale = 0;  // 2·max_k |x_k − mean(x)|, world units
};

// Draws the initial model with `rng` (3 uniforms per drawn point, x then y then z). Throws
// InputError when no point falls inside the box (scale_m too small for the density).
InitializationResult InitializeGaussians(const Eigen::Vector3d& min_world,
                                         const Eigen::Vector3d& max_world,
                                         double scale_m,
                                         const InitializationOptions& options,
                                         Rng* rng);

// Mean squared distance of every point to its k nearest other points, [N]. Exact, on a uniform
// grid of cells (deterministic, parallel over points). points [N, 3]; N > k.
std::vector<double> MeanSquaredKnnDistance(const std::vector<float>& points, int k);

}  // namespace eogs::train
