#include "mesh/triangle_mesh.h"

#include <Eigen/Geometry>

namespace eogs::mesh {

std::vector<Eigen::Vector3d> VertexNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d& p0 = mesh.vertices[f[0]];
    // The cross product's length is twice the area: area weighting for free.
    const Eigen::Vector3d n = (mesh.vertices[f[1]] - p0).cross(mesh.vertices[f[2]] - p0);
    for (int k = 0; k < 3; ++k) normals[f[k]] += n;
  }
  for (Eigen::Vector3d& n : normals) {
    const double len = n.norm();
    if (len > 0) n /= len;
  }
  return normals;
}

double SurfaceArea(const TriangleMesh& mesh) {
  double area = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d& p0 = mesh.vertices[f[0]];
    area += 0.5 * (mesh.vertices[f[1]] - p0).cross(mesh.vertices[f[2]] - p0).norm();
  }
  return area;
}

double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    volume += mesh.vertices[f[0]].dot(mesh.vertices[f[1]].cross(mesh.vertices[f[2]])) / 6.0;
  }
  return volume;
}

}  // namespace eogs::mesh
