// Per-view range image of METHOD §8.3: an altitude map seen through its affine camera, with the
// edge-aware surface normals and the cosine weights used by the TSDF.
#pragma once

#include "camera/affine_camera.h"
#include "util/image.h"

#include <Eigen/Core>

namespace eogs::fusion {

// One view's altitude map and camera. altitude_m: [1, H, W], metres above the WGS 84 ellipsoid,
// NaN = no observation; camera.width/height must equal the map's size.
struct AltitudeView {
  util::ImageF altitude_m;
  camera::AffineCamera camera;
};

struct RangeImage {
  Eigen::Vector3d view_dir_world = Eigen::Vector3d::UnitZ();  // d̂ = normalise(A⁻¹e₃), up the ray
  util::ImageF normal_world;  // [3, H, W] n̂ = normalise(∂col × ∂row) (points down for columns ≈
                              // east, rows ≈ south, and so
                              // oriented for mirrored cameras too); NaN where the altitude or a
                              // difference is NaN
  util::ImageF weight;  // [1, H, W] clamp(n̂·(−d̂), 0, 1); 0 where the normal is undefined
};

// World point (normalised scene frame) of pixel (col, row) at altitude a_m: A⁻¹((u, v, a) − b)
// with u, v the pixel-centre coordinates of camera/pixel_convention.h.
Eigen::Vector3d UnprojectPixel(const camera::AffineCamera& camera, int col, int row, double a_m);

// METHOD §8.3: unprojects every pixel, takes 5×5 one-sided differences (x₀ − x₋₂)/2 or
// (x₂ − x₀)/2 per image axis, keeping the side whose linear extrapolation |x∓₂ + 2(x∓₁ − x∓₂) − x₀|
// predicts the centre better (zero padding outside the image, as the reference), and forms the
// normal and the weight. Throws InputError when the map is not [1, H, W] of the camera's size or
// the camera is singular.
RangeImage BuildRangeImage(const AltitudeView& view);

}  // namespace eogs::fusion
