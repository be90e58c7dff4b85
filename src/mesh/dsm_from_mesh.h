// DSM from a georeferenced mesh: the highest surface over each cell centre, by rasterising every
// triangle at the cell centres it covers (barycentric interpolation of the vertex heights).
#pragma once

#include "io/raster_io.h"
#include "mesh/triangle_mesh.h"

namespace eogs::mesh {

// `grid` must be in the mesh's UTM zone, without rotation. Cells no triangle covers are NaN.
// Heights above the WGS 84 ellipsoid, as the mesh.
io::GeoRaster DsmFromMesh(const GeoMesh& mesh, const io::RasterGrid& grid);

}  // namespace eogs::mesh
