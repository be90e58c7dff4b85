// Binary little-endian PLY of a georeferenced mesh. Vertices are `property double x, y, z` =
// UTM easting, northing (metres, zone given by the "comment crs EPSG:<code>" header line) and
// height above the WGS 84 ellipsoid (metres): full precision, no offset to apply. Per-vertex
// float normals nx, ny, nz, and uchar red, green, blue when the mesh has colours. Faces are
// `property list uchar int vertex_indices`, counter-clockwise seen from outside.
#pragma once

#include "mesh/triangle_mesh.h"

#include <string>

namespace eogs::mesh {

// Writes atomically (temporary name, then rename). Throws IoError.
void WritePly(const std::string& path, const GeoMesh& mesh);

// Reads a binary little-endian PLY with vertex x, y, z (float or double; other vertex
// properties are skipped except red/green/blue) and triangle faces; the EPSG code comes from the
// "comment crs EPSG:<code>" line (0 when absent). Throws InputError naming the file.
GeoMesh ReadPly(const std::string& path);

}  // namespace eogs::mesh
