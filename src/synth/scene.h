// Synthetic urban scene for `eogs synth`: a height field (ellipsoidal heights, metres) on a
// north-up UTM grid with per-cell material, albedo (linear reflectance, RGB) and an ASPRS-like
// class. Row 0 is the NORTH edge; cell (col, row) covers easting [x0 + col*c, x0 + (col+1)*c] and
// northing [y1 - (row+1)*c, y1 - row*c] with c = cell_m, x0/y1 the west/north edges; the height
// field is sampled at cell centres and interpolated bilinearly between them.
//
// The generated domain is the requested square plus `domain_margin_m` on every side, so that
// every ray of an image that covers the square (with its own margin) stays inside the domain;
// the truth products cover the square only.
#pragma once

#include "util/image.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace eogs::synth {

// ASPRS LAS classes used by the truth classification raster.
inline constexpr std::uint8_t kClassGround = 2;
inline constexpr std::uint8_t kClassHighVegetation = 5;
inline constexpr std::uint8_t kClassBuilding = 6;

enum class Material : std::uint8_t {
  kGrass,
  kRoad,
  kParking,
  kRoof,
  kTree,
  kMarkerDark,
  kMarkerBright
};

struct SceneOptions {
  double size_m = 256;          // side of the square truth area, metres [32, 1024]
  double cell_m = 0.25;         // height-field cell, metres (0, 2]
  double domain_margin_m = 48;  // generated border around the square, metres [0, 500]
  // South-west corner of the square in UTM (metres); default near DFC2019 JAX_068 (Jacksonville).
  double origin_easting_m = 436000;
  double origin_northing_m = 3357400;
  int utm_zone = 17;  // 1..60
  bool utm_north = true;
  double ground_height_m = -25;       // mean ellipsoidal ground height, metres
  double terrain_relief_m = 1.5;      // amplitude of the gentle terrain undulation, metres [0, 20]
  double max_building_height_m = 40;  // tallest building, metres [5, 200]
  // Fraction of the square's area under building footprints that the generator aims for,
  // [0, 0.6] (JAX_068's truth: 0.43 building of all cells); buildings are drawn until it is
  // reached or a maximum number of attempts is spent (roads, lots, the marker and the 3 m
  // spacing make more than ~0.45 unreachable).
  double building_cover = 0.35;
  double marker_size_m = 8;  // bright square side, metres (>= 4 cells, capped at size_m / 5);
                             // a dark border of half that surrounds it
  std::uint64_t seed = 1;

  // Throws ConfigError naming the field.
  void Check() const;
};

// One axis-aligned square calibration target: a bright square on a dark square border, painted
// on flat ground (height `height_m`). Edges lie on height-field cell boundaries.
struct CornerMarker {
  double west_m = 0, east_m = 0, south_m = 0, north_m = 0;  // bright square, UTM metres
  double height_m = 0;                                      // ellipsoidal, metres
  double bright_albedo = 0, dark_albedo = 0;                // PAN-equivalent reflectance
};

// A parking stall where a car may be parked on a given date (axis-aligned rectangle, UTM metres).
struct ParkingStall {
  double west_m = 0, east_m = 0, south_m = 0, north_m = 0;
};

struct Scene {
  SceneOptions options;
  double west_m = 0, north_m = 0;  // UTM of the domain's north-west corner (includes margin)
  double cell_m = 0;
  int cols = 0, rows = 0;                // domain size in cells
  util::ImageF height_m;                 // [1, rows, cols] ellipsoidal heights
  util::ImageF ground_m;                 // [1, rows, cols] bare-terrain heights (under objects)
  util::ImageF albedo;                   // [3, rows, cols] linear RGB reflectance in [0, 1]
  util::Image<std::uint8_t> material;    // [1, rows, cols] Material
  util::Image<std::uint8_t> class_code;  // [1, rows, cols] kClass*
  std::vector<ParkingStall> stalls;
  CornerMarker marker;
  int num_buildings = 0, num_trees = 0;
  double building_fraction = 0;  // of the square's cells under building footprints
  float min_height_m = 0, max_height_m = 0;

  // UTM easting/northing of a continuous cell coordinate (col, row), integers = cell centres.
  double EastingOfCol(double col) const { return west_m + (col + 0.5) * cell_m; }
  double NorthingOfRow(double row) const { return north_m - (row + 0.5) * cell_m; }
  double ColOfEasting(double e) const { return (e - west_m) / cell_m - 0.5; }
  double RowOfNorthing(double n) const { return (north_m - n) / cell_m - 0.5; }

  // Bilinear height at a continuous cell coordinate; clamps outside the domain.
  float HeightAt(double col, double row) const {
    col = col < 0 ? 0 : (col > cols - 1 ? cols - 1 : col);
    row = row < 0 ? 0 : (row > rows - 1 ? rows - 1 : row);
    const int c0 = static_cast<int>(col) < cols - 1 ? static_cast<int>(col) : cols - 2;
    const int r0 = static_cast<int>(row) < rows - 1 ? static_cast<int>(row) : rows - 2;
    const float tc = static_cast<float>(col - c0), tr = static_cast<float>(row - r0);
    const float* h = height_m.plane(0) + static_cast<std::size_t>(r0) * cols + c0;
    return (h[0] * (1 - tc) + h[1] * tc) * (1 - tr) + (h[cols] * (1 - tc) + h[cols + 1] * tc) * tr;
  }
};

// Builds the scene deterministically from options (seed included). Throws ConfigError via
// options.Check().
Scene GenerateScene(const SceneOptions& options);

// The PAN-equivalent reflectance of linear RGB (the weights of the synthetic sensor).
inline float PanFromRgb(float r, float g, float b) { return 0.25f * r + 0.45f * g + 0.30f * b; }

}  // namespace eogs::synth
