// glTF 2.0 binary (.glb) of a georeferenced mesh, written with tinygltf (PRIVATE to this module).
// glTF is Y-up and single precision, so vertices are stored relative to a UTM origin with the
// axis mapping  glTF x = easting − E0,  y = height − H0,  z = −(northing − N0)  (right-handed,
// metres). The origin (E0, N0, H0), the EPSG code and the mapping are recorded in asset.extras
// {"origin_utm": [E0, N0, H0], "epsg": code, "axes": "x=east,y=up,z=-north",
//  "height_reference": "WGS 84 ellipsoid"} and in the JSON sidecar "<path>.json" (same keys plus
// "mesh": file name).
#pragma once

#include "mesh/triangle_mesh.h"

#include <Eigen/Core>

#include <string>

namespace eogs::mesh {

inline constexpr const char* kGltfAxes = "x=east,y=up,z=-north";

// Origin used by WriteGlb: the centre of the vertices' bounding box rounded to whole metres.
Eigen::Vector3d GltfOrigin(const TriangleMesh& mesh);

// Writes `path` and "<path>.json" atomically. Normals (unit, per vertex) always; COLOR_0 when the
// mesh has colours. Throws IoError.
void WriteGlb(const std::string& path, const GeoMesh& mesh);

// Reads a .glb written by WriteGlb back to UTM (for tests and tools): applies the origin and axis
// mapping found in asset.extras. Throws InputError naming the file.
GeoMesh ReadGlb(const std::string& path);

}  // namespace eogs::mesh
