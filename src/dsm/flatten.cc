#include "dsm/flatten.h"

#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace eogs::dsm {
namespace {

void CheckCellSize(double cell_size_m, const char* option) {
  if (!(cell_size_m > 0) || !std::isfinite(cell_size_m)) {
    throw ConfigError(std::string("dsm: cell size must be a positive number of metres (") + option +
                      "=" + std::to_string(cell_size_m) + ")");
  }
}

}  // namespace

DsmGrid GridForPoints(const std::vector<Eigen::Vector3d>& points, double cell_size_m) {
  CheckCellSize(cell_size_m, "cell_size_m");
  if (points.empty()) throw InputError("dsm: no point to rasterise; expected at least one point");
  double x_min = points[0].x(), x_max = x_min, y_min = points[0].y(), y_max = y_min;
  for (const Eigen::Vector3d& p : points) {
    x_min = std::min(x_min, p.x());
    x_max = std::max(x_max, p.x());
    y_min = std::min(y_min, p.y());
    y_max = std::max(y_max, p.y());
  }
  const double r = cell_size_m;
  DsmGrid grid;
  grid.cell_size_m = r;
  grid.x_min_m = std::floor(x_min / r) * r;
  grid.width = 1 + static_cast<int>(std::floor((x_max - grid.x_min_m) / r));
  grid.y_max_m = std::ceil(y_max / r) * r;
  grid.height = 1 - static_cast<int>(std::floor((y_min - grid.y_max_m) / r));
  return grid;
}

DsmGrid GridFromBounds(
    double x_min_m, double y_min_m, double x_max_m, double y_max_m, double cell_size_m) {
  CheckCellSize(cell_size_m, "--cell-size");
  for (const double v : {x_min_m, y_min_m, x_max_m, y_max_m}) {
    if (!std::isfinite(v)) throw ConfigError("dsm: --bounds must be finite numbers (--bounds)");
  }
  DsmGrid grid;
  grid.x_min_m = x_min_m;
  grid.y_max_m = y_max_m;
  grid.cell_size_m = cell_size_m;
  const double w = std::round((x_max_m - x_min_m) / cell_size_m);
  const double h = std::round((y_max_m - y_min_m) / cell_size_m);
  if (!(w >= 1) || !(h >= 1) || w > 1e6 || h > 1e6) {
    throw ConfigError("dsm: --bounds XMIN YMIN XMAX YMAX must span 1 to 1e6 cells of " +
                      std::to_string(cell_size_m) +
                      " m with xmax > xmin and ymax > ymin (--bounds=" + std::to_string(x_min_m) +
                      " " + std::to_string(y_min_m) + " " + std::to_string(x_max_m) + " " +
                      std::to_string(y_max_m) + ")");
  }
  grid.width = static_cast<int>(w);
  grid.height = static_cast<int>(h);
  return grid;
}

FlattenResult FlattenPoints(const std::vector<Eigen::Vector3d>& points, const DsmGrid& grid) {
  CheckCellSize(grid.cell_size_m, "cell_size_m");
  const int w = grid.width, h = grid.height;
  std::vector<double> sum(static_cast<std::size_t>(w) * h, 0.0);
  std::vector<int> count(sum.size(), 0);
  FlattenResult out;
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) continue;
    const double fi = std::floor((p.x() - grid.x_min_m) / grid.cell_size_m);
    const double fj = std::floor((grid.y_max_m - p.y()) / grid.cell_size_m);
    if (fi < -1 || fj < -1 || fi > w || fj > h) continue;
    const int i = static_cast<int>(fi), j = static_cast<int>(fj);
    bool used = false;
    for (int y = std::max(0, j - 1); y <= std::min(h - 1, j + 1); ++y) {
      for (int x = std::max(0, i - 1); x <= std::min(w - 1, i + 1); ++x) {
        const std::size_t k = static_cast<std::size_t>(y) * w + x;
        sum[k] += p.z();
        ++count[k];
        used = true;
      }
    }
    out.num_points_used += used;
  }
  out.height_m = util::ImageF(1, h, w, std::numeric_limits<float>::quiet_NaN());
  float* cells = out.height_m.plane(0);
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (count[k] == 0) continue;
    cells[k] = static_cast<float>(sum[k] / count[k]);
    ++out.num_valid_cells;
  }
  return out;
}

}  // namespace eogs::dsm
