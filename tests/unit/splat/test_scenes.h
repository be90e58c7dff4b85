// Seeded random Gaussian scenes and cameras shared by the splat tests.
#pragma once

#include "camera/affine_camera.h"
#include "splat/gaussian_model.h"

#include <cmath>
#include <cstdint>
#include <random>

namespace eogs::splat::test {

// A slightly oblique affine camera: `px_per_unit` pixels per world unit horizontally,
// altitude = 100 m per world unit.
inline camera::AffineCamera TestCamera(int width, int height, double px_per_unit) {
  camera::AffineCamera cam;
  cam.width = width;
  cam.height = height;
  const double su = px_per_unit / (0.5 * width), sv = px_per_unit / (0.5 * height);
  cam.A << su * 0.98, su * 0.17, su * 0.31,  //
      -sv * 0.12, sv * 1.02, -sv * 0.22,     //
      0.0, 0.0, 100.0;
  cam.b << 0.013, -0.021, 0.5;
  return cam;
}

// n Gaussians whose means project into (and somewhat beyond) the camera's raster, with
// standard deviations of sigma_px_min..sigma_px_max pixels, opacities in (0.05, 0.9) and
// random rotations and features.
inline GaussianModel RandomScene(int n,
                                 int d,
                                 std::uint32_t seed,
                                 const camera::AffineCamera& cam,
                                 double px_per_unit,
                                 double sigma_px_min,
                                 double sigma_px_max) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  GaussianModel m;
  m.Resize(n, d);
  const double half_x = 0.5 * cam.width / px_per_unit * 1.1,
               half_y = 0.5 * cam.height / px_per_unit * 1.1;
  for (int g = 0; g < n; ++g) {
    m.means[3 * g] = static_cast<float>((2 * unit(rng) - 1) * half_x);
    m.means[3 * g + 1] = static_cast<float>((2 * unit(rng) - 1) * half_y);
    m.means[3 * g + 2] = static_cast<float>(unit(rng) * 0.25);
    for (int k = 0; k < 3; ++k) {
      const double sigma_px = sigma_px_min + (sigma_px_max - sigma_px_min) * unit(rng);
      m.log_scales[3 * g + k] = static_cast<float>(std::log(sigma_px / px_per_unit));
    }
    for (int k = 0; k < 4; ++k) m.quats[4 * g + k] = static_cast<float>(normal(rng));
    m.opacity_logits[g] = static_cast<float>(Logit(0.05 + 0.85 * unit(rng)));
    for (int c = 0; c < d; ++c) m.features[g * d + c] = static_cast<float>(normal(rng));
  }
  return m;
}

}  // namespace eogs::splat::test
