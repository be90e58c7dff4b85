// The library's own triangle mesh: no CGAL or tinygltf type crosses a module boundary.
// Coordinates are metres in the frame the producer states (UTM easting/northing and ellipsoidal
// height for every product mesh; see GeoMesh).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace eogs::mesh {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;  // [V, 3] metres
  std::vector<Eigen::Vector3i> faces;     // [F, 3] vertex indices, counter-clockwise seen from
                                          // the outside (normal = (v1 - v0) x (v2 - v0))
  std::vector<Eigen::Vector3f> colors;    // [V, 3] linear RGB in [0, 1]; empty = no colour

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
};

// A mesh with UTM georeferencing: vertices are (easting_m, northing_m, height_m) in the UTM zone
// `epsg` (EPSG:326xx / 327xx), heights above the WGS 84 ellipsoid.
struct GeoMesh {
  TriangleMesh mesh;
  int epsg = 0;
};

// Area-weighted vertex normals (unit length; zero vector for an isolated vertex).
std::vector<Eigen::Vector3d> VertexNormals(const TriangleMesh& mesh);  // [V, 3]

// Sum of the triangle areas, m².
double SurfaceArea(const TriangleMesh& mesh);

// Signed enclosed volume by the divergence theorem, m³ (meaningful for a closed mesh; positive
// when the faces are oriented outwards).
double SignedVolume(const TriangleMesh& mesh);

}  // namespace eogs::mesh
