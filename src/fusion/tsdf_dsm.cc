#include "fusion/tsdf_dsm.h"

#include "util/error.h"
#include "util/parallel.h"

#include <cmath>
#include <limits>
#include <string>

namespace eogs::fusion {

io::RasterGrid DsmGridForVolume(const TsdfVolume& volume,
                                const Eigen::Vector3d& center_utm,
                                int epsg,
                                double cell_m) {
  EOGS_CHECK(cell_m > 0);
  const double voxel = volume.voxel_m();
  const Eigen::Vector3d lo = volume.origin_m() + center_utm;
  const Eigen::Vector3d hi = lo + Eigen::Vector3d(volume.dims().x(), volume.dims().y(), 0) * voxel;
  io::RasterGrid grid;
  const double xoff = std::floor(lo.x() / cell_m) * cell_m;
  const double yoff = std::ceil(hi.y() / cell_m) * cell_m;
  grid.width = static_cast<int>(std::ceil((hi.x() - xoff) / cell_m - 1e-9));
  grid.height = static_cast<int>(std::ceil((yoff - lo.y()) / cell_m - 1e-9));
  grid.geotransform = {xoff, cell_m, 0.0, yoff, 0.0, -cell_m};
  grid.crs_wkt = io::CrsWktFromUserInput("EPSG:" + std::to_string(epsg), "epsg");
  return grid;
}

void SetHeightRasterMetadata(io::GeoRaster& raster, const std::string& method) {
  raster.band_descriptions = {"height above the WGS 84 ellipsoid"};
  raster.band_units = {"metre"};
  raster.metadata["VERTICAL_REFERENCE"] = "heights above the WGS 84 ellipsoid (metres)";
  raster.metadata["EOGS_DSM_METHOD"] = method;
}

TsdfDsm DsmFromTsdf(const TsdfVolume& volume,
                    const Eigen::Vector3d& center_utm,
                    int epsg,
                    const io::RasterGrid& grid) {
  const auto& gt = grid.geotransform;
  EOGS_CHECK(gt[2] == 0 && gt[4] == 0 && grid.width > 0 && grid.height > 0);
  const Eigen::Vector3i dims = volume.dims();
  // Column surfaces, [ny, nx].
  std::vector<ColumnSurface> columns(static_cast<std::size_t>(dims.x()) * dims.y());
  util::ParallelFor(dims.y(), 4, [&](std::size_t begin, std::size_t end) {
    for (int j = static_cast<int>(begin); j < static_cast<int>(end); ++j) {
      for (int i = 0; i < dims.x(); ++i) {
        columns[static_cast<std::size_t>(j) * dims.x() + i] = volume.Surface(i, j);
      }
    }
  });
  auto column = [&](int i, int j) -> const ColumnSurface* {
    if (i < 0 || j < 0 || i >= dims.x() || j >= dims.y()) return nullptr;
    const ColumnSurface& c = columns[static_cast<std::size_t>(j) * dims.x() + i];
    return c.observed ? &c : nullptr;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  TsdfDsm out;
  for (io::GeoRaster* r : {&out.dsm, &out.confidence}) {
    r->data = util::ImageF(1, grid.height, grid.width, nan);
    r->geotransform = gt;
    r->has_geotransform = true;
    r->crs_wkt = grid.crs_wkt;
    r->epsg = epsg;
  }
  SetHeightRasterMetadata(out.dsm, "tsdf");
  out.confidence.band_descriptions = {"fused TSDF weight (sum of cosine weights over views)"};
  out.confidence.band_units = {""};
  out.confidence.metadata["EOGS_DSM_METHOD"] = "tsdf";
  const double voxel = volume.voxel_m();
  const Eigen::Vector3d origin = volume.origin_m();
  util::ParallelFor(grid.height, 8, [&](std::size_t begin, std::size_t end) {
    for (int row = static_cast<int>(begin); row < static_cast<int>(end); ++row) {
      for (int col = 0; col < grid.width; ++col) {
        const double e = gt[0] + (col + 0.5) * gt[1];
        const double n = gt[3] + (row + 0.5) * gt[5];
        // Continuous column index: column i has its centre at origin + (i + 0.5)·voxel.
        const double ci = (e - center_utm.x() - origin.x()) / voxel - 0.5;
        const double cj = (n - center_utm.y() - origin.y()) / voxel - 0.5;
        // Bilinear between the 4 surrounding column surfaces; on an axis where the cell centre
        // coincides with a column centre, only that column (no neighbour is needed there).
        const auto on_centre = [](double f) { return f < 1e-6 || f > 1 - 1e-6; };
        int i_lo = static_cast<int>(std::floor(ci)), j_lo = static_cast<int>(std::floor(cj));
        double fx = ci - i_lo, fy = cj - j_lo;
        int i_hi = i_lo + 1, j_hi = j_lo + 1;
        if (on_centre(fx)) {
          i_lo = i_hi = static_cast<int>(std::lround(ci));
          fx = 0;
        }
        if (on_centre(fy)) {
          j_lo = j_hi = static_cast<int>(std::lround(cj));
          fy = 0;
        }
        const ColumnSurface* c00 = column(i_lo, j_lo);
        const ColumnSurface* c10 = column(i_hi, j_lo);
        const ColumnSurface* c01 = column(i_lo, j_hi);
        const ColumnSurface* c11 = column(i_hi, j_hi);
        double z = 0, w = 0;
        if (c00 && c10 && c01 && c11) {
          z = (1 - fy) * ((1 - fx) * c00->z_m + fx * c10->z_m) +
              fy * ((1 - fx) * c01->z_m + fx * c11->z_m);
          w = (1 - fy) * ((1 - fx) * c00->weight + fx * c10->weight) +
              fy * ((1 - fx) * c01->weight + fx * c11->weight);
        } else {
          const ColumnSurface* nearest =
              column(static_cast<int>(std::lround(ci)), static_cast<int>(std::lround(cj)));
          if (!nearest) continue;
          z = nearest->z_m;
          w = nearest->weight;
        }
        out.dsm.data.at(0, row, col) = static_cast<float>(z + center_utm.z());
        out.confidence.data.at(0, row, col) = static_cast<float>(w);
      }
    }
  });
  return out;
}

}  // namespace eogs::fusion
