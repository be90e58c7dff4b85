#include "mesh/dsm_from_mesh.h"

#include "util/check.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace eogs::mesh {

io::GeoRaster DsmFromMesh(const GeoMesh& geo, const io::RasterGrid& grid) {
  const auto& gt = grid.geotransform;
  EOGS_CHECK(gt[2] == 0 && gt[4] == 0 && gt[1] != 0 && gt[5] != 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  io::GeoRaster out;
  out.data = util::ImageF(1, grid.height, grid.width, nan);
  out.geotransform = gt;
  out.has_geotransform = true;
  out.crs_wkt = grid.crs_wkt;
  out.epsg = geo.epsg;
  out.band_descriptions = {"height above the WGS 84 ellipsoid"};
  out.band_units = {"metre"};
  out.metadata["VERTICAL_REFERENCE"] = "heights above the WGS 84 ellipsoid (metres)";
  out.metadata["EOGS_DSM_METHOD"] = "mesh";
  float* dsm = out.data.plane(0);
  for (const Eigen::Vector3i& f : geo.mesh.faces) {
    // Triangle in continuous pixel coordinates (cell centres at integer + 0.5).
    Eigen::Vector2d p[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& v = geo.mesh.vertices[f[k]];
      p[k] = Eigen::Vector2d((v.x() - gt[0]) / gt[1], (v.y() - gt[3]) / gt[5]);
      z[k] = v.z();
    }
    const double area =
        (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (area == 0) continue;  // vertical or degenerate: covers no cell centre
    const int c0 =
        std::max(0, static_cast<int>(std::ceil(std::min({p[0].x(), p[1].x(), p[2].x()}) - 0.5)));
    const int c1 =
        std::min(grid.width - 1,
                 static_cast<int>(std::floor(std::max({p[0].x(), p[1].x(), p[2].x()}) - 0.5)));
    const int r0 =
        std::max(0, static_cast<int>(std::ceil(std::min({p[0].y(), p[1].y(), p[2].y()}) - 0.5)));
    const int r1 =
        std::min(grid.height - 1,
                 static_cast<int>(std::floor(std::max({p[0].y(), p[1].y(), p[2].y()}) - 0.5)));
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const Eigen::Vector2d q(c + 0.5, r + 0.5);
        auto edge = [&q](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
          return (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x();
        };
        // Barycentric weights; a centre on a shared edge counts for both triangles (max wins).
        const double w0 = edge(p[1], p[2]) / area;
        const double w1 = edge(p[2], p[0]) / area;
        const double w2 = edge(p[0], p[1]) / area;
        constexpr double kEps = -1e-12;
        if (w0 < kEps || w1 < kEps || w2 < kEps) continue;
        const float height = static_cast<float>(w0 * z[0] + w1 * z[1] + w2 * z[2]);
        float& cell = dsm[static_cast<std::size_t>(r) * grid.width + c];
        if (std::isnan(cell) || height > cell) cell = height;
      }
    }
  }
  return out;
}

}  // namespace eogs::mesh
