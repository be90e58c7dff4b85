// DSM from the fused TSDF (METHOD §8.6 with this project's sub-voxel zero crossing): per voxel
// column the highest crossing from positive above to negative below, linearly interpolated, then
// sampled at the DSM cell centres. Same conventions as every eogs DSM: UTM zone of the scene,
// Float32, NaN nodata, heights above the WGS 84 ellipsoid; plus a confidence raster (fused
// weight: sum over views of the cosine weights of the occupied voxel at the crossing).
#pragma once

#include "fusion/tsdf_volume.h"
#include "io/raster_io.h"

#include <Eigen/Core>

namespace eogs::fusion {

// Grid rule of the nadir DSM (METHOD §7.1, plyflatten) over the volume's horizontal extent in
// UTM: xoff = floor(x_min/r)·r, yoff = ceil(y_max/r)·r, north up, cell r = cell_m; CRS EPSG:epsg.
io::RasterGrid DsmGridForVolume(const TsdfVolume& volume,
                                const Eigen::Vector3d& center_utm,
                                int epsg,
                                double cell_m);

struct TsdfDsm {
  io::GeoRaster dsm;         // 1 band, metres above the WGS 84 ellipsoid, NaN = not observed
  io::GeoRaster confidence;  // 1 band, fused weight, NaN where the DSM is NaN
};

// Samples the column surfaces at the centres of `grid` (bilinear between the four nearest voxel
// columns when all are observed, else the nearest observed column; exact copy when the grid's
// cells are the voxel columns, as with SceneVolumeBounds and a cell of one voxel). center_utm =
// scene centre c. Needs grid without rotation.
TsdfDsm DsmFromTsdf(const TsdfVolume& volume,
                    const Eigen::Vector3d& center_utm,
                    int epsg,
                    const io::RasterGrid& grid);

// DSM metadata shared by the fusion products.
void SetHeightRasterMetadata(io::GeoRaster& raster, const std::string& method);

}  // namespace eogs::fusion
