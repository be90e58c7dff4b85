// Marching cubes at the level 0 of a scalar field sampled on a regular grid. Negative = inside.
// The per-configuration triangle table is generated from the cube's topology (not copied):
// on each face, the contour separates every run of inside corners from the rest, so that an
// ambiguous face (inside corners on a diagonal) is resolved identically by the two cells sharing
// it, and the surface is closed and 2-manifold wherever the field is defined. Faces are oriented
// with their normal towards positive values.
#pragma once

#include "mesh/triangle_mesh.h"

#include <Eigen/Core>

#include <functional>
#include <utility>

namespace eogs::fusion {

struct MarchingCubesGrid {
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();    // grid points per axis
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // position of grid point (0, 0, 0)
  double spacing = 1.0;                              // distance between grid points
  std::function<float(int i, int j, int k)> value;   // field at a grid point; NaN = undefined
  // Cells (i, j, k) with k in [first, second) are visited for the cell column (i, j); every
  // other cell must have all corners of one sign. Empty = all cells.
  std::function<std::pair<int, int>(int i, int j)> cell_range;
};

mesh::TriangleMesh MarchingCubes(const MarchingCubesGrid& grid);

}  // namespace eogs::fusion
