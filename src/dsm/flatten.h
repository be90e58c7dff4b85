// Point cloud -> DSM grid with the plyflatten rule of METHOD §7.1 (radius 1, σ = ∞): each point
// adds its height with weight 1 to its own cell and to the 8 neighbours; a cell holds the mean of
// the heights it received, NaN when it received none. Cells are north-up: column i covers
// [x_min + i·r, x_min + (i+1)·r), row j covers (y_max − (j+1)·r, y_max − j·r]; a point (x, y) is
// in cell (floor((x − x_min)/r), floor((y_max − y)/r)).
#pragma once

#include "util/image.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace eogs::dsm {

struct DsmGrid {
  double x_min_m = 0;  // easting of the left edge of column 0
  double y_max_m = 0;  // northing of the top edge of row 0
  double cell_size_m = 0.5;
  int width = 0;
  int height = 0;

  // GDAL order: (x_min, r, 0, y_max, 0, −r).
  std::array<double, 6> Geotransform() const {
    return {x_min_m, cell_size_m, 0.0, y_max_m, 0.0, -cell_size_m};
  }
};

// The grid plyflatten derives from the points (METHOD §7.1): xoff = floor(x_min/r)·r,
// xsize = 1 + floor((x_max − xoff)/r), yoff = ceil(y_max/r)·r, ysize = 1 − floor((y_min − yoff)/r).
// Throws ConfigError unless cell_size_m > 0 and finite, InputError when `points` is empty.
DsmGrid GridForPoints(const std::vector<Eigen::Vector3d>& points, double cell_size_m);

// A user grid with gdalwarp's -te/-tr meaning: left edge x_min, top edge y_max, width =
// round((x_max − x_min)/r), height = round((y_max − y_min)/r). Throws ConfigError naming the
// option (-te, -tr) for a non-positive or non-finite size or an extent of less than one cell.
DsmGrid GridFromBounds(
    double x_min_m, double y_min_m, double x_max_m, double y_max_m, double cell_size_m);

struct FlattenResult {
  util::ImageF height_m;     // [1, height, width], NaN where no point contributed
  long num_points_used = 0;  // points whose 3 × 3 block touches the grid
  long num_valid_cells = 0;
};

// Rasterises (easting_m, northing_m, height_m) points onto `grid` with the rule above. Points
// outside the grid still reach the border cells their 3 × 3 block covers, so a sub-grid of a
// larger grid holds the same values as the larger grid there.
FlattenResult FlattenPoints(const std::vector<Eigen::Vector3d>& points, const DsmGrid& grid);

}  // namespace eogs::dsm
